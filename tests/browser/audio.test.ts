/**
 * Decoding in Chromium: any rate and channel count → mono 16 kHz features;
 * and how much the browser's resampler (OfflineAudioContext) changes the
 * features against the Python loader (resample_poly) on 44.1 kHz stereo speech.
 */
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { type App, OUT, openApp, wavBytes } from './harness';

let app: App;
const files = new Map<string, Buffer>();
beforeAll(async () => {
  app = await openApp('bench.html');
  await app.page.route('**/files/*', (route) => {
    const b = files.get(route.request().url().split('/').pop()!);
    return b ? route.fulfill({ status: 200, body: b }) : route.fulfill({ status: 404 });
  });
});
afterAll(async () => app?.close());

type Result = {
  ok: boolean;
  error?: string;
  channels?: number;
  sampleRate?: number;
  samples16k?: number;
  frames?: number;
  features?: number[];
};
const decode = (name: string): Promise<Result> =>
  app.page.evaluate(
    ([u, n]) => window.__bench.decodeAndExtract(u, n) as Promise<Result>,
    [`${app.url}files/${name}`, name],
  );

function tone(sr: number, channels: number, seconds = 1.0): Buffer {
  const n = Math.round(sr * seconds);
  const ch = Array.from({ length: channels }, (_, c) =>
    Float32Array.from({ length: n }, (_, i) => 0.3 * Math.sin((2 * Math.PI * 200 * i) / sr) * (1 - 0.05 * c)),
  );
  return wavBytes(ch, sr);
}

describe('decoding any rate and channel count', () => {
  for (const [sr, ch] of [
    [8000, 1],
    [96000, 1],
    [44100, 2],
    [48000, 6],
  ] as const) {
    it(`${sr} Hz, ${ch} channel${ch > 1 ? 's' : ''}`, async () => {
      files.set(`t${sr}_${ch}.wav`, tone(sr, ch));
      const r = await decode(`t${sr}_${ch}.wav`);
      expect(r.ok, r.error).toBe(true);
      expect(r.channels).toBe(ch);
      expect(Math.abs(r.samples16k! - 16000)).toBeLessThanOrEqual(1);
      expect(r.frames).toBe(31);
      const f0 = Array.from({ length: r.frames! }, (_, k) => r.features![k * 33]).slice(2, -2);
      for (const v of f0) expect(Math.abs(v - 200)).toBeLessThan(1.5);
    });
  }
  it('refuses a non-audio and an empty file with a message', async () => {
    files.set('x.wav', Buffer.from('not audio'));
    files.set('e.wav', Buffer.alloc(0));
    expect((await decode('x.wav')).error).toMatch(/could not be decoded as audio/);
    expect((await decode('e.wav')).error).toMatch(/is empty/);
  });
});

describe('long WAVs decode in pieces (bounded memory), equal to one whole-file decode', () => {
  for (const [sr, ch] of [
    [44100, 2],
    [48000, 1],
    [22050, 1],
    [8000, 1],
  ] as const) {
    it(`${sr} Hz, ${ch} channel${ch > 1 ? 's' : ''}, 130 s (three pieces)`, async () => {
      const n = sr * 130;
      let s = 1;
      const chans = Array.from({ length: ch }, (_, c) =>
        Float32Array.from({ length: n }, (_, i) => {
          s = (s * 16807) % 2147483647;
          return 0.3 * Math.sin(i * 0.013 * (1 + c + i / n)) + 0.2 * (s / 2147483647 - 0.5);
        }),
      );
      files.set(`long${sr}.wav`, wavBytes(chans, sr));
      const r = await app.page.evaluate(
        (u) => (window.__bench.piecesVsWhole as (u: string) => Promise<Record<string, number | boolean>>)(u),
        `${app.url}files/long${sr}.wav`,
      );
      expect(r.pieces).toBe(r.whole);
      expect(r.maxAbs as number).toBeLessThanOrEqual(1.2e-7); // a float ulp at these amplitudes
      expect(r.shared).toBe(true); // the feature Workers read it in place
    });
  }
});

/** A 16-bit WAV with a WAVE_FORMAT_EXTENSIBLE header (40-byte 'fmt ', PCM sub-format), as many recorders write. */
function extensible(channels: Float32Array[], sr: number): Buffer {
  const plain = wavBytes(channels, sr);
  const c = channels.length;
  const fmt = Buffer.alloc(48);
  fmt.write('fmt ', 0);
  fmt.writeUInt32LE(40, 4);
  fmt.writeUInt16LE(0xfffe, 8);
  fmt.writeUInt16LE(c, 10);
  fmt.writeUInt32LE(sr, 12);
  fmt.writeUInt32LE(sr * c * 2, 16);
  fmt.writeUInt16LE(c * 2, 20);
  fmt.writeUInt16LE(16, 22);
  fmt.writeUInt16LE(22, 24); // extension size
  fmt.writeUInt16LE(16, 26); // valid bits
  fmt.writeUInt32LE(c === 2 ? 3 : 4, 28); // channel mask
  Buffer.from('0100000000001000800000aa00389b71', 'hex').copy(fmt, 32); // KSDATAFORMAT_SUBTYPE_PCM
  const out = Buffer.concat([plain.subarray(0, 12), fmt, plain.subarray(36)]);
  out.writeUInt32LE(out.length - 8, 4);
  return out;
}

/** The WAV with a 2-byte 'junk' chunk before its data: the samples start 2 bytes later. */
function withChunk(wav: Buffer): Buffer {
  const junk = Buffer.from([0x6a, 0x75, 0x6e, 0x6b, 2, 0, 0, 0, 0, 0]);
  const out = Buffer.concat([wav.subarray(0, 36), junk, wav.subarray(36)]);
  out.writeUInt32LE(out.length - 8, 4);
  return out;
}

describe('a 16 kHz WAV is read directly, to the values the browser decodes', () => {
  const speech = (c: number) =>
    Float32Array.from({ length: 16000 * 20 }, (_, i) => 0.4 * Math.sin(i * 0.021 * (1 + c)) * Math.sin(i / 3000));
  for (const [label, make] of [
    ['16-bit, mono', () => wavBytes([speech(0)], 16000)],
    ['16-bit, stereo', () => wavBytes([speech(0), speech(1)], 16000)],
    ['32-bit float, stereo', () => wavBytes([speech(0), speech(1)], 16000, 'float32')],
    ['24-bit (through the decoder)', () => wavBytes([speech(0)], 16000, 'pcm24')],
    ['16-bit, stereo, extensible header', () => extensible([speech(0), speech(1)], 16000)],
    [
      '32-bit float after a 2-byte chunk (samples not 4-byte aligned)',
      () => withChunk(wavBytes([speech(0)], 16000, 'float32')),
    ],
  ] as const) {
    it(label, async () => {
      const name = `direct-${label.replace(/\W+/g, '-')}.wav`;
      files.set(name, make());
      const r = await app.page.evaluate(
        (u) => (window.__bench.directVsDecoder as (u: string) => Promise<Record<string, unknown>>)(u),
        `${app.url}files/${name}`,
      );
      expect(r.direct).toBe(16000 * 20);
      expect(r.decoder).toBe(r.direct);
      expect(r.channels).toEqual(label.includes('stereo') ? [2, 2] : [1, 1]);
      expect(r.via).toEqual([label.includes('24-bit') ? 'decoder' : 'file', 'decoder']);
      expect(r.maxAbs).toBe(0);
      const [direct, decoder] = r.peaks as number[];
      expect(direct).toBeGreaterThan(0.3); // the peak the direct read finds on the way, as the decoder's path finds it
      expect(direct).toBe(decoder);
    });
  }
});

describe('a recording too long for the memory the tab is granted', () => {
  it('says so, with the size it needed and what to do, instead of freezing or a decoder error', async () => {
    files.set('big.wav', tone(16000, 1, 90));
    const r = await app.page.evaluate(async (u) => {
      const Real = SharedArrayBuffer;
      const refuse = (n: number) => {
        if (n > 4_000_000) throw new RangeError('Array buffer allocation failed');
      };
      // the browser refuses any allocation of the recording's size (as a tab near its memory limit does)
      (globalThis as { SharedArrayBuffer: unknown }).SharedArrayBuffer = class extends Real {
        constructor(n: number) {
          refuse(n);
          super(n);
        }
      };
      try {
        return await (window.__bench.decodeAndExtract as (u: string, n: string) => Promise<{ error?: string }>)(
          u,
          'big.wav',
        );
      } finally {
        (globalThis as { SharedArrayBuffer: unknown }).SharedArrayBuffer = Real;
      }
    }, `${app.url}files/big.wav`);
    expect(r.error).toMatch(
      /"big\.wav" is too long for the memory this browser tab may use \(2 minutes need about \d+ MiB\)/,
    );
    expect(r.error).toMatch(/split the recording into parts/);
  });
});

describe('browser resampler vs the Python loader', () => {
  it('44.1 kHz stereo speech: feature differences (printed)', async () => {
    files.set('s.wav', readFileSync('tests/vectors/resample/speech44k_stereo.wav'));
    const r = await decode('s.wav');
    const b = readFileSync('tests/vectors/resample/python_features.f32');
    const py = new Float32Array(b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength));
    expect(r.frames! * 33).toBe(py.length);
    let mfccMax = 0;
    let mfccSum = 0;
    let f0Sum = 0;
    let f0N = 0;
    let agree = 0;
    const scale = new Float64Array(33);
    for (let k = 0; k < r.frames!; k++) for (let j = 1; j < 33; j++) scale[j] += Math.abs(py[k * 33 + j]) / r.frames!;
    for (let k = 0; k < r.frames!; k++) {
      for (let j = 1; j < 33; j++) {
        const d = Math.abs(r.features![k * 33 + j] - py[k * 33 + j]);
        mfccMax = Math.max(mfccMax, d);
        mfccSum += d;
      }
      const a = r.features![k * 33];
      const p = py[k * 33];
      if (a > 0 === p > 0) agree++;
      if (a > 0 && p > 0) {
        f0Sum += Math.abs(a - p);
        f0N++;
      }
    }
    const report = {
      frames: r.frames,
      mfccMaxAbsDiff: mfccMax,
      mfccMeanAbsDiff: mfccSum / (r.frames! * 32),
      mfccMeanAbsValue: scale.reduce((x, y) => x + y, 0) / 32,
      f0MeanAbsDiffHz: f0Sum / Math.max(1, f0N),
      voicingAgreement: agree / r.frames!,
    };
    console.log('browser vs Python resampling, 44.1 kHz stereo speech:', JSON.stringify(report));
    writeFileSync(join(OUT, 'resample-difference.json'), JSON.stringify(report, null, 1));
    // Different resamplers: small, not zero. Bounds from the measurement, with margin.
    expect(report.mfccMeanAbsDiff).toBeLessThan(0.05 * report.mfccMeanAbsValue);
    expect(report.voicingAgreement).toBeGreaterThan(0.95);
    expect(report.f0MeanAbsDiffHz).toBeLessThan(2);
  });
});
