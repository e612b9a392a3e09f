import { readFileSync } from 'node:fs';

/** Read a mono float32 (format 3) or 16-bit PCM WAV written by the vector script. */
export function readWav(path: string): { samples: Float32Array; sampleRate: number } {
  const b = readFileSync(path);
  let off = 12;
  let fmt = 0;
  let channels = 0;
  let sampleRate = 0;
  let bits = 0;
  while (off + 8 <= b.length) {
    const id = b.toString('ascii', off, off + 4);
    const size = b.readUInt32LE(off + 4);
    const body = off + 8;
    if (id === 'fmt ') {
      fmt = b.readUInt16LE(body);
      channels = b.readUInt16LE(body + 2);
      sampleRate = b.readUInt32LE(body + 4);
      bits = b.readUInt16LE(body + 14);
      if (fmt === 0xfffe) fmt = b.readUInt16LE(body + 24);
    } else if (id === 'data') {
      if (channels !== 1) throw new Error(`${path}: expected mono`);
      const n = size / (bits / 8);
      const samples = new Float32Array(n);
      for (let i = 0; i < n; i++)
        samples[i] = fmt === 3 ? b.readFloatLE(body + 4 * i) : b.readInt16LE(body + 2 * i) / 32768;
      return { samples, sampleRate };
    }
    off = body + size + (size & 1);
  }
  throw new Error(`${path}: no data chunk`);
}
