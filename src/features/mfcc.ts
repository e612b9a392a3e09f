/**
 * MFCC exactly as meyda 5.6.3 computes them (docs/field-notes.md), without
 * allocating per frame: the window, the real FFT, the mel filterbank and the
 * DCT matrix are built once. meyda itself (src/features/meyda-mfcc.ts) stays
 * the reference and the fallback; tests/unit/features-mfcc.test.ts checks the
 * two agree to 1e-4 on every frame of the committed inputs and of random and
 * speech-like signals (measured: 0 — only the FFT's float64 rounding differs,
 * and the float32 roundings below absorb it).
 *
 * meyda's chain, reproduced step by step, with its float32 roundings:
 *   w_i = f32(0.5 − 0.5·cos(2πi/(N−1)))            symmetric Hann
 *   X = FFT(x·w) (float64),  amp_k = f32(|X_k|), k < N/2 (Nyquist dropped)
 *   pow_k = f32(amp_k²)
 *   band_b = Σ_k f32(F_b[k]·pow_k), accumulated in float32, k ascending
 *   log_b = f32(ln(band_b + 1))
 *   c_i = 2·Σ_b log_b·cos(π/B·(b + ½)·i) (float64, b ascending), i < n
 * with the filterbank F of createMelFilterBank(max(melBands, n), sr, N):
 * edges f32(i·Δmel) → f32(700·(exp(mel/1125) − 1)) Hz → floor((N+1)·f/sr),
 * triangles peaking at 1, values in float64.
 */
import type { FeatureConfig } from '../contracts';
import { RealFft } from './fft';

const f32 = Math.fround;

/** meyda 5.6.3's symmetric Hann window (float32). */
export function meydaHann(n: number): Float32Array {
  const w = new Float32Array(n);
  for (let i = 0; i < n; i++) w[i] = 0.5 - 0.5 * Math.cos((2 * Math.PI * i) / (n - 1));
  return w;
}

/** meyda 5.6.3's mel filterbank: numFilters rows of N/2 + 1 float64 weights. */
export function meydaMelFilterBank(numFilters: number, sampleRate: number, bufferSize: number): Float64Array[] {
  const toMel = (f: number) => 1125 * Math.log(1 + f / 700);
  const toHz = (m: number) => 700 * (Math.exp(m / 1125) - 1);
  const step = (toMel(sampleRate / 2) - toMel(0)) / (numFilters + 1);
  const bins: number[] = [];
  for (let i = 0; i < numFilters + 2; i++) {
    const mel = f32(i * step);
    const hz = f32(toHz(mel));
    bins.push(Math.floor(((bufferSize + 1) * hz) / sampleRate));
  }
  const bank: Float64Array[] = [];
  for (let j = 0; j < numFilters; j++) {
    const row = new Float64Array(bufferSize / 2 + 1);
    const [a, b, c] = [bins[j], bins[j + 1], bins[j + 2]];
    for (let i = a; i < b; i++) row[i] = (i - a) / (b - a);
    for (let i = b; i < c; i++) row[i] = (c - i) / (c - b);
    bank.push(row);
  }
  return bank;
}

export class Mfcc {
  private readonly size: number;
  private readonly nCoef: number;
  private readonly nBands: number;
  private readonly win: Float32Array;
  private readonly xw: Float64Array; // the windowed frame
  private readonly fft: RealFft;
  private readonly re: Float64Array;
  private readonly im: Float64Array;
  private readonly pow: Float32Array;
  // Filterbank as sparse rows: band b covers bins [lo[b], hi[b]) with weights wt[off[b] + k − lo[b]].
  private readonly lo: Int32Array;
  private readonly hi: Int32Array;
  private readonly off: Int32Array;
  private readonly wt: Float64Array;
  private readonly logs: Float64Array;
  private readonly cos: Float64Array; // [nCoef × nBands]

  constructor(cfg: FeatureConfig) {
    const { bufferSize, melBands, numberOfMFCCCoefficients, windowingFunction } = cfg.mfcc;
    if (windowingFunction !== 'hanning') {
      throw new Error(`fast MFCC implements meyda's "hanning" window only, not "${windowingFunction}"`);
    }
    // meyda clamps the coefficient count to [1, 40] and builds max(melBands, n) filters.
    this.nCoef = Math.min(40, Math.max(1, numberOfMFCCCoefficients || 13));
    this.nBands = Math.max(melBands, numberOfMFCCCoefficients);
    this.size = bufferSize;
    this.win = meydaHann(bufferSize);
    this.xw = new Float64Array(bufferSize);
    this.fft = new RealFft(bufferSize);
    this.re = new Float64Array(bufferSize / 2 + 1);
    this.im = new Float64Array(bufferSize / 2 + 1);
    this.pow = new Float32Array(bufferSize / 2);
    const bank = meydaMelFilterBank(this.nBands, cfg.sampleRate, bufferSize);
    this.lo = new Int32Array(this.nBands);
    this.hi = new Int32Array(this.nBands);
    this.off = new Int32Array(this.nBands);
    const weights: number[] = [];
    for (let b = 0; b < this.nBands; b++) {
      // meyda sums over k < N/2 only; zero weights add exact zeros, so only the support matters.
      let lo = -1;
      let hi = -1;
      for (let k = 0; k < bufferSize / 2; k++) {
        if (bank[b][k] !== 0) {
          if (lo < 0) lo = k;
          hi = k + 1;
        }
      }
      if (lo < 0) lo = hi = 0;
      this.lo[b] = lo;
      this.hi[b] = hi;
      this.off[b] = weights.length;
      for (let k = lo; k < hi; k++) weights.push(bank[b][k]);
    }
    this.wt = Float64Array.from(weights);
    this.logs = new Float64Array(this.nBands);
    this.cos = new Float64Array(this.nCoef * this.nBands);
    const L = this.nBands;
    const piN = Math.PI / L;
    for (let i = 0; i < this.nCoef; i++)
      for (let b = 0; b < L; b++) this.cos[i * L + b] = Math.cos(piN * (b + 0.5) * i);
  }

  /** MFCC 0…n−1 of one window (length bufferSize) written into out at offset. */
  compute(frame: Float32Array, out: Float32Array, offset: number): void {
    if (frame.length !== this.size) throw new Error(`MFCC window must have ${this.size} samples, got ${frame.length}`);
    const { re, im, pow, lo, hi, off, wt, logs, cos, nBands, nCoef, xw, win } = this;
    // float32 × float32 is exact in float64, as in meyda's pointwise product.
    for (let i = 0; i < xw.length; i++) xw[i] = frame[i] * win[i];
    this.fft.forward(xw, re, im);
    const half = this.size >> 1;
    for (let k = 0; k < half; k++) {
      const amp = f32(Math.sqrt(re[k] * re[k] + im[k] * im[k]));
      pow[k] = amp * amp;
    }
    for (let b = 0; b < nBands; b++) {
      let acc = 0;
      const o = off[b] - lo[b];
      for (let k = lo[b]; k < hi[b]; k++) acc = f32(acc + f32(wt[o + k] * pow[k]));
      logs[b] = f32(Math.log(acc + 1));
    }
    for (let i = 0; i < nCoef; i++) {
      let s = 0;
      const r = i * nBands;
      for (let b = 0; b < nBands; b++) s += logs[b] * cos[r + b];
      out[offset + i] = 2 * s;
    }
  }
}
