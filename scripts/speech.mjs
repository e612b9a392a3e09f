// Speech-like benchmark audio of any length: the committed eSpeak NG test
// utterances tiled with short pauses, as a 16 kHz mono 16-bit WAV.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { root } from './setup.mjs';

function readWavF32(path) {
  const b = readFileSync(path);
  let off = 12;
  while (off < b.length) {
    const id = b.toString('ascii', off, off + 4);
    const size = b.readUInt32LE(off + 4);
    if (id === 'data') return new Float32Array(b.buffer.slice(b.byteOffset + off + 8, b.byteOffset + off + 8 + size));
    off += 8 + size + (size & 1);
  }
  throw new Error(`${path}: no data chunk`);
}

let utterances = null;

export function speechSamples(seconds) {
  utterances ??= ['espeak_male', 'espeak_female'].map((n) =>
    readWavF32(join(root, 'tests', 'vectors', 'features', `${n}.wav`)),
  );
  const n = Math.round(seconds * 16000);
  const x = new Float32Array(n);
  for (let o = 0, i = 0; o < n; i++) {
    const u = utterances[i % utterances.length];
    x.set(u.subarray(0, Math.min(u.length, n - o)), o);
    o += u.length + 4800;
  }
  return x;
}

export function speechWav(seconds) {
  const x = speechSamples(seconds);
  const buf = Buffer.alloc(44 + x.length * 2);
  buf.write('RIFF', 0);
  buf.writeUInt32LE(36 + x.length * 2, 4);
  buf.write('WAVEfmt ', 8);
  buf.writeUInt32LE(16, 16);
  buf.writeUInt16LE(1, 20);
  buf.writeUInt16LE(1, 22);
  buf.writeUInt32LE(16000, 24);
  buf.writeUInt32LE(32000, 28);
  buf.writeUInt16LE(2, 32);
  buf.writeUInt16LE(16, 34);
  buf.write('data', 36);
  buf.writeUInt32LE(x.length * 2, 40);
  for (let i = 0; i < x.length; i++)
    buf.writeInt16LE(Math.max(-32768, Math.min(32767, Math.round(x[i] * 32767))), 44 + 2 * i);
  return buf;
}
