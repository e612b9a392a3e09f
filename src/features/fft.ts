/**
 * Allocation-free radix-2/4 FFTs in float64 for the feature path (MFCC, YIN).
 * Everything (twiddles, bit reversal, scratch) is built once per size; a
 * transform allocates nothing. Complex data are interleaved (re, im, re, im…),
 * which makes a real signal of length 2m the complex input of an m-point FFT
 * as it is.
 *
 * About 315 lines, knowingly: the complex FFT and the real FFT built on it
 * share their tables and their unrolled first stages; split, each half would
 * only make sense with the other open beside it.
 */

/**
 * Complex FFT of size n (a power of two ≥ 4), out of place: a bit-reversed
 * gather fused with the first stages (an 8-point DFT when log2 n is odd, else
 * a 4-point one), then radix-4 decimation-in-time stages.
 */
export class ComplexFft {
  readonly n: number;
  private readonly perm: Uint32Array; // bit reversal
  private readonly odd: boolean; // log2 n odd: radix 8 first
  // Radix-4 stage with quarter size h: W^k, W^2k, W^3k (W = e^{−2πi/4h}), k < h,
  // as (re, im) × 3 per k, stages one after the other.
  private readonly tw: Float64Array;

  constructor(n: number) {
    if (n < 4 || (n & (n - 1)) !== 0) throw new Error(`FFT size must be a power of two ≥ 4, got ${n}`);
    this.n = n;
    const bits = Math.log2(n);
    this.perm = new Uint32Array(n);
    for (let i = 0; i < n; i++) {
      let j = 0;
      for (let b = 0; b < bits; b++) j |= ((i >> b) & 1) << (bits - 1 - b);
      this.perm[i] = j;
    }
    this.odd = bits % 2 === 1;
    const tw: number[] = [];
    for (let h = this.odd ? 8 : 4; h < n; h <<= 2) {
      for (let k = 0; k < h; k++) {
        const a = (-2 * Math.PI * k) / (4 * h);
        tw.push(Math.cos(a), Math.sin(a), Math.cos(2 * a), Math.sin(2 * a), Math.cos(3 * a), Math.sin(3 * a));
      }
    }
    this.tw = Float64Array.from(tw);
  }

  /** out = DFT(input): X_k = Σ x_m e^{−2πikm/n}; both interleaved, length 2n, distinct arrays. */
  forward(input: Float64Array, out: Float64Array): void {
    const { n, perm, tw } = this;
    const d = out;
    let h: number;
    if (this.odd) {
      // Three radix-2 stages as one 8-point DFT of u_q = input[perm[s + rev3(q)]]:
      // E = DFT4(u0, u2, u4, u6), O = DFT4(u1, u3, u5, u7), U_k = E_k ± W8^k·O_k.
      const r = Math.SQRT1_2;
      for (let s = 0; s < n; s += 8) {
        const a0 = 2 * perm[s];
        const a1 = 2 * perm[s + 2];
        const a2 = 2 * perm[s + 1];
        const a3 = 2 * perm[s + 3];
        const b0 = 2 * perm[s + 4];
        const b1 = 2 * perm[s + 6];
        const b2 = 2 * perm[s + 5];
        const b3 = 2 * perm[s + 7];
        // E
        let t0r = input[a0] + input[a2];
        let t0i = input[a0 + 1] + input[a2 + 1];
        let t1r = input[a0] - input[a2];
        let t1i = input[a0 + 1] - input[a2 + 1];
        let t2r = input[a1] + input[a3];
        let t2i = input[a1 + 1] + input[a3 + 1];
        let t3r = input[a1] - input[a3];
        let t3i = input[a1 + 1] - input[a3 + 1];
        const e0r = t0r + t2r;
        const e0i = t0i + t2i;
        const e2r = t0r - t2r;
        const e2i = t0i - t2i;
        const e1r = t1r + t3i; // t1 − i·t3
        const e1i = t1i - t3r;
        const e3r = t1r - t3i; // t1 + i·t3
        const e3i = t1i + t3r;
        // O
        t0r = input[b0] + input[b2];
        t0i = input[b0 + 1] + input[b2 + 1];
        t1r = input[b0] - input[b2];
        t1i = input[b0 + 1] - input[b2 + 1];
        t2r = input[b1] + input[b3];
        t2i = input[b1 + 1] + input[b3 + 1];
        t3r = input[b1] - input[b3];
        t3i = input[b1 + 1] - input[b3 + 1];
        const o0r = t0r + t2r;
        const o0i = t0i + t2i;
        const o2r = t0r - t2r;
        const o2i = t0i - t2i;
        const o1r = t1r + t3i;
        const o1i = t1i - t3r;
        const o3r = t1r - t3i;
        const o3i = t1i + t3r;
        // W8^1·O1 = (1 − i)/√2·O1, W8^2·O2 = −i·O2, W8^3·O3 = −(1 + i)/√2·O3
        const p1r = r * (o1r + o1i);
        const p1i = r * (o1i - o1r);
        const p2r = o2i;
        const p2i = -o2r;
        const p3r = r * (o3i - o3r);
        const p3i = -r * (o3r + o3i);
        const o = 2 * s;
        d[o] = e0r + o0r;
        d[o + 1] = e0i + o0i;
        d[o + 8] = e0r - o0r;
        d[o + 9] = e0i - o0i;
        d[o + 2] = e1r + p1r;
        d[o + 3] = e1i + p1i;
        d[o + 10] = e1r - p1r;
        d[o + 11] = e1i - p1i;
        d[o + 4] = e2r + p2r;
        d[o + 5] = e2i + p2i;
        d[o + 12] = e2r - p2r;
        d[o + 13] = e2i - p2i;
        d[o + 6] = e3r + p3r;
        d[o + 7] = e3i + p3i;
        d[o + 14] = e3r - p3r;
        d[o + 15] = e3i - p3i;
      }
      h = 8;
    } else {
      // Two radix-2 stages with twiddles 1 and −i.
      for (let s = 0; s < n; s += 4) {
        const i0 = 2 * perm[s];
        const i1 = 2 * perm[s + 1];
        const i2 = 2 * perm[s + 2];
        const i3 = 2 * perm[s + 3];
        const r0 = input[i0] + input[i1];
        const q0 = input[i0 + 1] + input[i1 + 1];
        const r1 = input[i0] - input[i1];
        const q1 = input[i0 + 1] - input[i1 + 1];
        const r2 = input[i2] + input[i3];
        const q2 = input[i2 + 1] + input[i3 + 1];
        const r3 = input[i2] - input[i3];
        const q3 = input[i2 + 1] - input[i3 + 1];
        const o = 2 * s;
        d[o] = r0 + r2;
        d[o + 1] = q0 + q2;
        d[o + 4] = r0 - r2;
        d[o + 5] = q0 - q2;
        // (r3 + i·q3)·(−i) = q3 − i·r3
        d[o + 2] = r1 + q3;
        d[o + 3] = q1 - r3;
        d[o + 6] = r1 - q3;
        d[o + 7] = q1 + r3;
      }
      h = 4;
    }
    let t = 0;
    for (; h < n; h <<= 2) {
      const size = h << 2;
      const h2 = 2 * h;
      for (let s = 0; s < n; s += size) {
        for (let k = 0, q = t; k < h; k++, q += 6) {
          const i0 = 2 * (s + k);
          const i1 = i0 + h2;
          const i2 = i1 + h2;
          const i3 = i2 + h2;
          const w1r = tw[q];
          const w1i = tw[q + 1];
          const w2r = tw[q + 2];
          const w2i = tw[q + 3];
          const w3r = tw[q + 4];
          const w3i = tw[q + 5];
          // after bit reversal the second quarter takes W^2k, the third W^k, the fourth W^3k
          const a0r = d[i0];
          const a0i = d[i0 + 1];
          const x1r = d[i1];
          const x1i = d[i1 + 1];
          const p1r = w2r * x1r - w2i * x1i;
          const p1i = w2r * x1i + w2i * x1r;
          const x2r = d[i2];
          const x2i = d[i2 + 1];
          const p2r = w1r * x2r - w1i * x2i;
          const p2i = w1r * x2i + w1i * x2r;
          const x3r = d[i3];
          const x3i = d[i3 + 1];
          const p3r = w3r * x3r - w3i * x3i;
          const p3i = w3r * x3i + w3i * x3r;
          const t0r = a0r + p1r;
          const t0i = a0i + p1i;
          const t1r = a0r - p1r;
          const t1i = a0i - p1i;
          const u0r = p2r + p3r;
          const u0i = p2i + p3i;
          const u1r = p2r - p3r;
          const u1i = p2i - p3i;
          d[i0] = t0r + u0r;
          d[i0 + 1] = t0i + u0i;
          d[i2] = t0r - u0r;
          d[i2 + 1] = t0i - u0i;
          // t1 ∓ i·u1
          d[i1] = t1r + u1i;
          d[i1 + 1] = t1i - u1r;
          d[i3] = t1r - u1i;
          d[i3 + 1] = t1i + u1r;
        }
      }
      t += 6 * h;
    }
  }
}

/**
 * Real FFT of size n (a power of two ≥ 8) through one complex FFT of n/2:
 * spectrum bins 0 … n/2 (inclusive) of a real signal, and the inverse of a
 * Hermitian spectrum back to a real signal.
 */
export class RealFft {
  readonly n: number;
  private readonly half: ComplexFft;
  private readonly z: Float64Array; // interleaved, n/2 complex
  private readonly zin: Float64Array;
  // e^{−2πik/n}, k = 0 … n/2
  private readonly wr: Float64Array;
  private readonly wi: Float64Array;

  constructor(n: number) {
    if (n < 8 || (n & (n - 1)) !== 0) throw new Error(`real FFT size must be a power of two ≥ 8, got ${n}`);
    this.n = n;
    const m = n >> 1;
    this.half = new ComplexFft(m);
    this.z = new Float64Array(n);
    this.zin = new Float64Array(n);
    this.wr = new Float64Array(m + 1);
    this.wi = new Float64Array(m + 1);
    for (let k = 0; k <= m; k++) {
      const a = (-2 * Math.PI * k) / n;
      this.wr[k] = Math.cos(a);
      this.wi[k] = Math.sin(a);
    }
  }

  /** Bins 0 … n/2 of the DFT of the real x (length n) into outRe/outIm (length ≥ n/2 + 1). */
  forward(x: Float64Array, outRe: Float64Array, outIm: Float64Array): void {
    const m = this.n >> 1;
    const { z, wr, wi } = this;
    // x read as m complex samples z_j = x_{2j} + i·x_{2j+1}.
    this.half.forward(x, z);
    // X_k = E_k + W^k O_k, E_k = (Z_k + conj Z_{m−k})/2, O_k = (Z_k − conj Z_{m−k})/(2i);
    // bin m−k from the same pair: E_{m−k} = conj E_k, O_{m−k} = conj O_k, W^{m−k} = −conj W^k.
    const r0 = z[0];
    const i0 = z[1];
    outRe[0] = r0 + i0;
    outIm[0] = 0;
    outRe[m] = r0 - i0;
    outIm[m] = 0;
    for (let k = 1, j = m - 1; k <= j; k++, j--) {
      const r1 = z[2 * k];
      const i1 = z[2 * k + 1];
      const r2 = z[2 * j];
      const i2 = z[2 * j + 1];
      const er = 0.5 * (r1 + r2);
      const ei = 0.5 * (i1 - i2);
      const or = 0.5 * (i1 + i2);
      const oi = -0.5 * (r1 - r2);
      const c = wr[k];
      const s = wi[k];
      const tr = c * or - s * oi;
      const ti = c * oi + s * or;
      outRe[k] = er + tr;
      outIm[k] = ei + ti;
      outRe[j] = er - tr;
      outIm[j] = ti - ei;
    }
  }

  /**
   * The real signal p (length n) whose DFT has bins 0 … n/2 given in
   * inRe/inIm (Hermitian: bins above n/2 are the conjugates), i.e.
   * p_j = (1/n) Σ_k P_k e^{2πijk/n}. inRe/inIm are left unchanged.
   */
  inverse(inRe: Float64Array, inIm: Float64Array, out: Float64Array): void {
    const m = this.n >> 1;
    const { zin, wr, wi } = this;
    const sc = 1 / m;
    // With E_k = (P_k + conj P_{m−k})/2 and O_k = (P_k − conj P_{m−k})·conj(W^k)/2,
    // z = p_even + i·p_odd has DFT E + i·O. Through IDFT(Y) = swap(DFT(swap(Y)))/m
    // (swap(a + ib) = b + ia) applied to Y = O + i·E, the DFT of swap(Y)/m is
    // swap(IDFT(Y)) = p_even + i·p_odd: interleaved, that is p itself.
    // swap(Y) = conj(E − i·O); bin m−k from the same pair (E, O conjugate there).
    {
      const r1 = inRe[0];
      const i1 = inIm[0];
      const r2 = inRe[m];
      const i2 = -inIm[m];
      const er = 0.5 * (r1 + r2);
      const ei = 0.5 * (i1 + i2);
      const or = 0.5 * (r1 - r2);
      const oi = 0.5 * (i1 - i2);
      zin[0] = (er + oi) * sc;
      zin[1] = (or - ei) * sc;
    }
    for (let k = 1, j = m - 1; k <= j; k++, j--) {
      const r1 = inRe[k];
      const i1 = inIm[k];
      const r2 = inRe[j];
      const i2 = -inIm[j];
      const er = 0.5 * (r1 + r2);
      const ei = 0.5 * (i1 + i2);
      const dr = 0.5 * (r1 - r2);
      const di = 0.5 * (i1 - i2);
      const c = wr[k];
      const s = wi[k];
      // O = d · conj(W^k)
      const or = dr * c + di * s;
      const oi = di * c - dr * s;
      zin[2 * k] = (er + oi) * sc;
      zin[2 * k + 1] = (or - ei) * sc;
      zin[2 * j] = (er - oi) * sc;
      zin[2 * j + 1] = (or + ei) * sc;
    }
    this.half.forward(zin, out);
  }
}
