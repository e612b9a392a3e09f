/**
 * Savitzky–Golay smoothing with the result of scipy.signal.savgol_filter(x,
 * window, order, mode='interp'): interior points use the least-squares
 * convolution weights; the first and last window//2 points are the values at
 * those positions of the polynomial fitted to the first / last `window` samples.
 * A series shorter than the window is returned unchanged (scipy refuses it).
 */

/** Least-squares fit matrix: row t gives the weights that evaluate, at position t of a window, the degree-`order` polynomial fitted to the window. */
function fitMatrix(window: number, order: number): Float64Array[] {
  const m = order + 1;
  // A: window × m Vandermonde on positions 0…window−1 centred at (window−1)/2.
  const c = (window - 1) / 2;
  const A: number[][] = Array.from({ length: window }, (_, i) => Array.from({ length: m }, (_, j) => (i - c) ** j));
  // N = (AᵀA)⁻¹ by Gauss–Jordan; weights W = A N Aᵀ (the hat matrix).
  const ata: number[][] = Array.from({ length: m }, (_, r) =>
    Array.from({ length: m }, (_, s) => A.reduce((acc, row) => acc + row[r] * row[s], 0)),
  );
  const inv = invert(ata);
  return Array.from({ length: window }, (_, t) => {
    const w = new Float64Array(window);
    for (let i = 0; i < window; i++) {
      let s = 0;
      for (let r = 0; r < m; r++) for (let q = 0; q < m; q++) s += A[t][r] * inv[r][q] * A[i][q];
      w[i] = s;
    }
    return w;
  });
}

function invert(a: number[][]): number[][] {
  const n = a.length;
  const m = a.map((row, i) => [...row, ...Array.from({ length: n }, (_, j) => (i === j ? 1 : 0))]);
  for (let col = 0; col < n; col++) {
    let piv = col;
    for (let r = col + 1; r < n; r++) if (Math.abs(m[r][col]) > Math.abs(m[piv][col])) piv = r;
    [m[col], m[piv]] = [m[piv], m[col]];
    const d = m[col][col];
    for (let j = 0; j < 2 * n; j++) m[col][j] /= d;
    for (let r = 0; r < n; r++) {
      if (r === col) continue;
      const f = m[r][col];
      for (let j = 0; j < 2 * n; j++) m[r][j] -= f * m[col][j];
    }
  }
  return m.map((row) => row.slice(n));
}

const cache = new Map<string, Float64Array[]>();

function weights(window: number, order: number): Float64Array[] {
  if (window % 2 !== 1 || window < 1)
    throw new Error(`Savitzky–Golay window must be a positive odd number, got ${window}`);
  if (order >= window) throw new Error(`Savitzky–Golay order ${order} must be less than the window ${window}`);
  const key = `${window}/${order}`;
  let w = cache.get(key);
  if (!w) {
    w = fitMatrix(window, order);
    cache.set(key, w);
  }
  return w;
}

/**
 * Smooth `channels` interleaved series in place-free fashion: x is row-major
 * [frames × channels]; returns a new array of the same shape.
 */
export function savgol(x: Float32Array, frames: number, channels: number, window: number, order: number): Float32Array {
  const out = new Float32Array(x.length);
  if (frames < window) {
    out.set(x);
    return out;
  }
  const W = weights(window, order);
  const h = (window - 1) / 2;
  const mid = W[h];
  const col = new Float64Array(frames); // one channel, contiguous
  for (let ch = 0; ch < channels; ch++) {
    for (let t = 0; t < frames; t++) col[t] = x[t * channels + ch];
    // The interior weights are symmetric (mid[h − k] = mid[h + k]): fold each pair before weighting it.
    for (let t = h; t < frames - h; t++) {
      let s = mid[h] * col[t];
      for (let k = 1; k <= h; k++) s += mid[h - k] * (col[t - k] + col[t + k]);
      out[t * channels + ch] = s;
    }
    for (let t = 0; t < h; t++) {
      let a = 0;
      let b = 0;
      for (let i = 0; i < window; i++) {
        a += W[t][i] * col[i];
        b += W[window - h + t][i] * col[frames - window + i];
      }
      out[t * channels + ch] = a;
      out[(frames - h + t) * channels + ch] = b;
    }
  }
  return out;
}
