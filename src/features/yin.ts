/**
 * F0 by YIN (de Cheveigné & Kawahara 2002), our own implementation; the numpy
 * twin is export/s2m/features.py (`yin_difference`, `yin_pick`).
 *
 * On a window x of N samples (N = cfg.f0.bufferSize) with integration window
 * W = N/2: d(τ) = Σ_{j<W} (x_j − x_{j+τ})², d'(τ) = d(τ)·τ / Σ_{i≤τ} d(i);
 * the first τ in [floor(sr/fmax), ceil(sr/fmin)] with d'(τ) < threshold, then
 * descend while d'(τ+1) < d'(τ); parabolic interpolation of d' around τ;
 * F0 = sr / τ*. Unvoiced (0) when no lag passes or the RMS is below the gate.
 * d(τ) is computed lag by lag and stops once the answer is known.
 */
import type { FeatureConfig } from '../contracts';

export function yinLags(cfg: FeatureConfig): [number, number] {
  const w = cfg.f0.bufferSize >> 1;
  return [
    Math.max(2, Math.floor(cfg.sampleRate / cfg.f0.fmaxHz)),
    Math.min(w - 2, Math.ceil(cfg.sampleRate / cfg.f0.fminHz)),
  ];
}

export class Yin {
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
  f0(frame: Float32Array): number {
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
