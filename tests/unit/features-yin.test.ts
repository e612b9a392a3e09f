/**
 * The O(N log N) YIN (src/features/yin.ts `Yin`) against the original
 * lag-by-lag one (`YinReference`) on every frame of every committed feature
 * input and of seeded random and speech-like signals: identical voicing on
 * every frame, F0 within 0.01 Hz where voiced. Also checks the rounding bound
 * the fast path relies on (its difference function vs the direct sums).
 */
import { describe, expect, it } from 'vitest';
import { featureConfig } from '../../src/contracts';
import { RealFft } from '../../src/features/fft';
import { frameCentre, frameCount, windowAt } from '../../src/features/framing';
import { Yin, YinReference, yinLags } from '../../src/features/yin';
import { committedInputs, rng, syntheticSignals } from './features-signals';

const cfg = featureConfig;

interface Tally {
  frames: number;
  voiced: number;
  mismatches: number;
  f0Max: number;
  fallbacks: number;
}

function compare(x: Float32Array): Tally {
  const fast = new Yin(cfg);
  const ref = new YinReference(cfg);
  const w = new Float32Array(cfg.f0.bufferSize);
  const frames = frameCount(x.length, cfg.sampleRate);
  const t: Tally = { frames, voiced: 0, mismatches: 0, f0Max: 0, fallbacks: 0 };
  for (let k = 0; k < frames; k++) {
    windowAt(x, frameCentre(k, cfg.sampleRate), w);
    const a = fast.f0(w);
    const b = ref.f0(w);
    if (!Number.isFinite(a)) t.mismatches++;
    if (a > 0 !== b > 0) t.mismatches++;
    else if (b > 0) {
      t.voiced++;
      t.f0Max = Math.max(t.f0Max, Math.abs(a - b));
    }
  }
  t.fallbacks = fast.fallbacks;
  return t;
}

const total: Tally = { frames: 0, voiced: 0, mismatches: 0, f0Max: 0, fallbacks: 0 };
function add(t: Tally): void {
  total.frames += t.frames;
  total.voiced += t.voiced;
  total.mismatches += t.mismatches;
  total.f0Max = Math.max(total.f0Max, t.f0Max);
  total.fallbacks += t.fallbacks;
}

describe('fast YIN equals the reference YIN', () => {
  let speechFrames = 0;
  let speechFallbacks = 0;
  for (const { name, samples } of committedInputs()) {
    it(`committed input ${name}`, () => {
      const t = compare(samples);
      add(t);
      if (name.startsWith('espeak') || name.startsWith('pipeline')) {
        speechFrames += t.frames;
        speechFallbacks += t.fallbacks;
      }
      expect(t.mismatches).toBe(0);
      expect(t.f0Max).toBeLessThanOrEqual(0.01);
    });
  }
  for (const { name, samples } of syntheticSignals()) {
    it(`signal ${name}`, () => {
      const t = compare(samples);
      add(t);
      expect(t.mismatches).toBe(0);
      expect(t.f0Max).toBeLessThanOrEqual(0.01);
    });
  }
  it('random windows near the RMS gate and the threshold', () => {
    // Periodic + noise mixtures whose d′ minimum lands near the threshold, at levels around the gate.
    const r = rng(3);
    const fast = new Yin(cfg);
    const ref = new YinReference(cfg);
    const w = new Float32Array(cfg.f0.bufferSize);
    const t: Tally = { frames: 0, voiced: 0, mismatches: 0, f0Max: 0, fallbacks: 0 };
    for (let trial = 0; trial < 3000; trial++) {
      const f = 50 + 500 * r();
      const noise = 0.3 + 0.5 * r();
      const level = cfg.f0.rmsGate * (0.5 + 3 * r());
      const ph = r() * 6.283;
      for (let i = 0; i < w.length; i++)
        w[i] = level * (Math.sin((2 * Math.PI * f * i) / cfg.sampleRate + ph) + noise * 2 * (r() - 0.5));
      const a = fast.f0(w);
      const b = ref.f0(w);
      t.frames++;
      if (a > 0 !== b > 0) t.mismatches++;
      else if (b > 0) {
        t.voiced++;
        t.f0Max = Math.max(t.f0Max, Math.abs(a - b));
      }
    }
    t.fallbacks = fast.fallbacks;
    add(t);
    expect(t.voiced).toBeGreaterThan(100);
    expect(t.voiced).toBeLessThan(2900);
    expect(t.mismatches).toBe(0);
    expect(t.f0Max).toBeLessThanOrEqual(0.01);
  });
  it('reports the totals; speech rarely needs the reference', () => {
    console.log(
      `fast YIN vs reference: ${total.frames} frames, ${total.voiced} voiced in both, ` +
        `${total.mismatches} voicing mismatches, F0 max |diff| ${total.f0Max.toExponential(3)} Hz, ` +
        `${total.fallbacks} frames recomputed by the reference (speech: ${speechFallbacks} of ${speechFrames})`,
    );
    expect(total.mismatches).toBe(0);
    expect(total.f0Max).toBeLessThanOrEqual(0.01);
    expect(speechFallbacks).toBeLessThanOrEqual(0.01 * speechFrames);
  });
});

describe('the rounding bound the fast YIN relies on', () => {
  it('FFT difference function is within 1e-12·E of the direct sums (bound used: 1e-10·E)', () => {
    // As Yin does: x − mean over [0, L), L = W + τmax + 1, zeros after; E = Σ_{j<L} (x_j − mean)².
    const n = cfg.f0.bufferSize;
    const w = n >> 1;
    const [, tauMax] = yinLags(cfg);
    const L = w + tauMax + 1;
    const fft = new RealFft(n);
    const h = w + 1;
    const [xr, xi, ar, ai] = [0, 0, 0, 0].map(() => new Float64Array(h));
    const seg = new Float64Array(n);
    const xc = new Float64Array(n);
    const rr = new Float64Array(n);
    const x = new Float64Array(n);
    const r = rng(11);
    let worst = 0;
    const signals = syntheticSignals();
    for (let trial = 0; trial < 600; trial++) {
      const s = signals[trial % signals.length].samples;
      const c = Math.floor(r() * s.length);
      const win = windowAt(s, c, new Float32Array(n));
      const dc = trial % 3 === 0 ? 0.5 * (r() - 0.5) : 0;
      let mean = 0;
      for (let i = 0; i < n; i++) x[i] = Math.fround(win[i] + dc);
      for (let i = 0; i < L; i++) mean += x[i];
      mean /= L;
      let e = 0;
      for (let i = 0; i < L; i++) {
        xc[i] = x[i] - mean;
        seg[i] = i < w ? xc[i] : 0;
        e += xc[i] * xc[i];
      }
      if (e === 0) continue;
      fft.forward(xc, xr, xi);
      fft.forward(seg, ar, ai);
      for (let k = 0; k < h; k++) {
        const pr = ar[k] * xr[k] + ai[k] * xi[k];
        const pi = ar[k] * xi[k] - ai[k] * xr[k];
        ar[k] = pr;
        ai[k] = pi;
      }
      fft.inverse(ar, ai, rr);
      for (let tau = 1; tau <= tauMax + 1; tau++) {
        let d = 0;
        let e0 = 0;
        let et = 0;
        for (let j = 0; j < w; j++) {
          const diff = x[j] - x[j + tau];
          d += diff * diff;
          e0 += xc[j] * xc[j];
          et += xc[j + tau] * xc[j + tau];
        }
        worst = Math.max(worst, Math.abs(e0 + et - 2 * rr[tau] - d) / e);
      }
    }
    console.log(`YIN difference function, FFT vs direct: max |diff| / E = ${worst.toExponential(3)}`);
    expect(worst).toBeLessThan(1e-12);
  });
});
