/**
 * F0 by YIN (de Cheveigné & Kawahara 2002), our own implementation; the numpy
 * twin is export/s2m/shared/features.py (`yin_difference`, `yin_pick`).
 *
 * On a window x of N samples (N = cfg.f0.bufferSize) with integration window
 * W = N/2: d(τ) = Σ_{j<W} (x_j − x_{j+τ})², d'(τ) = d(τ)·τ / Σ_{i≤τ} d(i);
 * the first τ in [floor(sr/fmax), ceil(sr/fmin)] with d'(τ) < threshold, then
 * descend while d'(τ+1) < d'(τ); parabolic interpolation of d' around τ;
 * F0 = sr / τ*. Unvoiced (0) when no lag passes or the RMS is below the gate.
 *
 * Two implementations of the same definition:
 * - `YinReference` computes d(τ) lag by lag (O(N·τ) per frame) and stops once
 *   the answer is known — the original implementation, kept as the reference.
 * - `Yin` (the one the feature path uses) computes every d(τ) at once in
 *   O(N log N): d(τ) = Σ_{j<W} x_j² + Σ_{j<W} x_{j+τ}² − 2·r(τ), with the
 *   cross-correlation r(τ) = Σ_{j<W} x_j·x_{j+τ} from real FFTs of size N
 *   (two forward, one inverse) and the energies from a prefix sum, all on the
 *   window minus its mean (which leaves d unchanged); per frame it allocates
 *   nothing. Its d(τ) differ from the reference's by rounding only; every
 *   decision (threshold, descent, the sign of the parabola) carries a bound
 *   on that rounding, and a frame where any decision is closer than the
 *   bound, or where the interpolated F0 could move by more than 1e-3 Hz, is
 *   recomputed by the reference (`Yin.fallbacks` counts them: 1 frame in
 *   ~7,800 of the test signals, 0 in speech). Voicing is therefore identical
 *   to the reference and F0 within 1e-3 Hz (measured: 1e-12 Hz).
 */
import type { FeatureConfig } from '../contracts';
import { RealFft } from './fft';

export function yinLags(cfg: FeatureConfig): [number, number] {
  const w = cfg.f0.bufferSize >> 1;
  return [
    Math.max(2, Math.floor(cfg.sampleRate / cfg.f0.fmaxHz)),
    Math.min(w - 2, Math.ceil(cfg.sampleRate / cfg.f0.fminHz)),
  ];
}

/** The original lag-by-lag YIN: the reference the fast one is held to (and its fallback). */
export class YinReference {
  private readonly x: Float64Array;
  private readonly dn: Float64Array;
  private readonly tauMin: number;
  private readonly tauMax: number;

  constructor(private readonly cfg: FeatureConfig) {
    this.x = new Float64Array(cfg.f0.bufferSize);
    [this.tauMin, this.tauMax] = yinLags(cfg);
    this.dn = new Float64Array(this.tauMax + 2);
  }

  /** F0 in Hz of one window (float32 samples), 0 when unvoiced. */
  f0(frame: ArrayLike<number>): number {
    const { x, dn, tauMin, tauMax } = this;
    const n = x.length;
    const w = n >> 1;
    let energy = 0;
    for (let i = 0; i < n; i++) {
      x[i] = frame[i];
      energy += x[i] * x[i];
    }
    if (Math.sqrt(energy / n) < this.cfg.f0.rmsGate) return 0;
    const thr = this.cfg.f0.threshold;
    let cum = 0;
    let found = -1;
    // dn[τ] = d'(τ) for τ = 1 … τmax+1, filled on demand.
    const fill = (tau: number): void => {
      let s = 0;
      for (let j = 0; j < w; j++) {
        const diff = x[j] - x[j + tau];
        s += diff * diff;
      }
      cum += s;
      dn[tau] = cum > 0 ? (s * tau) / cum : 1;
    };
    for (let tau = 1; tau <= tauMax + 1; tau++) {
      fill(tau);
      if (found < 0 && tau >= tauMin && tau <= tauMax && dn[tau] < thr) found = tau;
      if (found >= 0 && tau >= found + 1 && (tau > tauMax || !(dn[tau] < dn[tau - 1]))) break;
    }
    if (found < 0) return 0;
    let tau = found;
    while (tau + 1 <= tauMax && dn[tau + 1] < dn[tau]) tau++;
    const y0 = dn[tau - 1];
    const y1 = dn[tau];
    const y2 = dn[tau + 1];
    const den = y0 - 2 * y1 + y2;
    const shift = den > 0 ? (0.5 * (y0 - y2)) / den : 0;
    return this.cfg.sampleRate / (tau + Math.max(-0.5, Math.min(0.5, shift)));
  }
}

/**
 * Bound on |d_fast(τ) − d_reference(τ)| as a multiple of E = Σ_{j<L} (x_j − mean)².
 * Measured: ≤ 1e-13·E on 600 windows × 268 lags of the test signals, with and
 * without DC (tests/unit/features-yin.test.ts, which fails above 1e-12·E); the
 * reference's own 512-term sums are off by ≤ 512·u·d ≤ 2048·u·E ≈ 2.3e-13·E
 * (u = 2^−53). 1e-10 leaves a margin of ~300× over the sum of the two.
 */
const D_ERR = 1e-10;
/** Largest F0 change (Hz) the interpolation may carry before the frame goes to the reference. */
const F0_ERR_HZ = 1e-3;

/** Fast YIN: same numbers as YinReference (see the module comment), O(N log N), allocation-free. */
export class Yin {
  private readonly n: number;
  private readonly w: number;
  private readonly tauMin: number;
  private readonly tauMax: number;
  private readonly L: number; // samples d(τ) reads: W + τmax + 1
  private readonly x: Float64Array;
  private readonly xc: Float64Array; // x − mean on [0, L), zeros after
  private readonly sq: Float64Array; // prefix sums of xc²: sq[i] = Σ_{j<i} xc_j²
  private readonly fft: RealFft;
  private readonly xr: Float64Array;
  private readonly xi: Float64Array;
  private readonly ar: Float64Array;
  private readonly ai: Float64Array;
  private readonly seg: Float64Array; // x_0 … x_{W−1}, zeros after
  private readonly r: Float64Array;
  private readonly dn: Float64Array;
  private readonly eb: Float64Array; // error bound of dn
  private readonly ref: YinReference;
  /** Frames handed to the reference because a decision was within the rounding bound (for tests and benches). */
  fallbacks = 0;

  constructor(private readonly cfg: FeatureConfig) {
    const n = cfg.f0.bufferSize;
    this.n = n;
    this.w = n >> 1;
    [this.tauMin, this.tauMax] = yinLags(cfg);
    this.L = this.w + this.tauMax + 1;
    this.x = new Float64Array(n);
    this.xc = new Float64Array(n);
    this.sq = new Float64Array(this.L + 1);
    this.fft = new RealFft(n);
    const h = (n >> 1) + 1;
    this.xr = new Float64Array(h);
    this.xi = new Float64Array(h);
    this.ar = new Float64Array(h);
    this.ai = new Float64Array(h);
    this.seg = new Float64Array(n);
    this.r = new Float64Array(n);
    this.dn = new Float64Array(this.tauMax + 2);
    this.eb = new Float64Array(this.tauMax + 2);
    this.ref = new YinReference(cfg);
  }

  /** F0 in Hz of one window (float32 samples), 0 when unvoiced. */
  f0(frame: Float32Array): number {
    const { x, sq, seg, n, w, tauMin, tauMax, dn, eb } = this;
    let energy = 0;
    for (let i = 0; i < n; i++) {
      x[i] = frame[i];
      energy += x[i] * x[i];
    }
    // The same gate, computed the same way, as the reference: identical decision.
    if (Math.sqrt(energy / n) < this.cfg.f0.rmsGate) return 0;

    // d(τ) only reads x_0 … x_{L−1}, L = W + τmax + 1. It does not change when a
    // constant is subtracted, so the FFT works on x − mean over [0, L): its
    // rounding then scales with the energy of what varies, not with a DC offset.
    // Except when x_0 … x_{W−1} are all 0 (the first frame, onsets after digital
    // silence): then r ≡ 0 exactly and every d(τ) below is the reference's own
    // sum, term by term in the same order, so the two agree bit for bit (δ = 0).
    const { xc, L } = this;
    let head = 0;
    while (head < w && x[head] === 0) head++;
    const exact = head === w;
    let mean = 0;
    if (!exact) {
      for (let i = 0; i < L; i++) mean += x[i];
      mean /= L;
    }
    sq[0] = 0;
    for (let i = 0; i < w; i++) {
      const v = x[i] - mean;
      xc[i] = v;
      seg[i] = v; // seg[W …] stay 0
      sq[i + 1] = sq[i] + v * v;
    }
    for (let i = w; i < L; i++) {
      const v = x[i] - mean;
      xc[i] = v; // xc[L …] stay 0
      sq[i + 1] = sq[i] + v * v;
    }
    const eL = sq[L];
    // x constant on [0, L): every difference is exactly 0, the reference's d′ is 1 everywhere.
    if (eL === 0) return 0;
    // r(τ) = Σ_{j<W} xc_j xc_{j+τ} = IDFT(conj(SEG)·XC)(τ); no wrap-around for τ + W ≤ L ≤ N.
    const { xr, xi, ar, ai, r } = this;
    this.fft.forward(xc, xr, xi);
    this.fft.forward(seg, ar, ai);
    for (let k = 0; k <= w; k++) {
      const pr = ar[k] * xr[k] + ai[k] * xi[k];
      const pi = ar[k] * xi[k] - ai[k] * xr[k];
      ar[k] = pr;
      ai[k] = pi;
    }
    this.fft.inverse(ar, ai, r);

    const e0 = sq[w];
    const delta = exact ? 0 : D_ERR * eL;
    const thr = this.cfg.f0.threshold;
    let cum = 0;
    let found = -1;
    let sure = true;
    for (let tau = 1; tau <= tauMax + 1; tau++) {
      let s = e0 + (sq[tau + w] - sq[tau]) - 2 * r[tau];
      if (s < 0) s = 0;
      cum += s;
      const slack = tau * delta;
      if (cum <= 2 * slack) {
        // The reference's cum may be exactly 0 here (dn = 1): undecidable from rounded
        // values, unless they are exact (δ = 0, cum = 0).
        dn[tau] = 1;
        eb[tau] = delta === 0 ? 0 : Number.POSITIVE_INFINITY;
      } else {
        const v = (s * tau) / cum;
        dn[tau] = v;
        eb[tau] = (1.01 * (slack * (1 + v))) / (cum - slack);
      }
      if (tau >= tauMin && tau <= tauMax && found < 0) {
        const m = dn[tau] - thr;
        if (!(Math.abs(m) > eb[tau])) sure = false;
        if (m < 0) found = tau;
      }
      if (found >= 0 && tau >= found + 1 && (tau > tauMax || !(dn[tau] < dn[tau - 1]))) break;
    }
    if (!sure) return this.reference(frame);
    if (found < 0) return 0;
    let tau = found;
    for (;;) {
      const step = tau + 1 <= tauMax;
      if (step && !(Math.abs(dn[tau + 1] - dn[tau]) > eb[tau + 1] + eb[tau])) return this.reference(frame);
      if (!(step && dn[tau + 1] < dn[tau])) break;
      tau++;
    }
    const y0 = dn[tau - 1];
    const y1 = dn[tau];
    const y2 = dn[tau + 1];
    const den = y0 - 2 * y1 + y2;
    const e0b = eb[tau - 1];
    const e1b = eb[tau];
    const e2b = eb[tau + 1];
    const denErr = e0b + 2 * e1b + e2b;
    if (!(Math.abs(den) > denErr)) return this.reference(frame);
    let shift = 0;
    if (den > 0) {
      shift = (0.5 * (y0 - y2)) / den;
      const shiftErr = (0.5 * (e0b + e2b) + Math.abs(shift) * denErr) / (den - denErr);
      const t = tau - 0.5;
      if ((this.cfg.sampleRate / (t * t)) * shiftErr > F0_ERR_HZ) return this.reference(frame);
    }
    return this.cfg.sampleRate / (tau + Math.max(-0.5, Math.min(0.5, shift)));
  }

  private reference(frame: Float32Array): number {
    this.fallbacks++;
    return this.ref.f0(frame);
  }
}
