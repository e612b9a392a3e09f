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
    [16000, 1],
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
