/** The feature path's FFTs (src/features/fft.ts) against a direct DFT. */
import { describe, expect, it } from 'vitest';
import { ComplexFft, RealFft } from '../../src/features/fft';
import { rng } from './features-signals';

function dft(re: ArrayLike<number>, im: ArrayLike<number>, sign = -1): [Float64Array, Float64Array] {
  const n = re.length;
  const or = new Float64Array(n);
  const oi = new Float64Array(n);
  for (let k = 0; k < n; k++) {
    let sr = 0;
    let si = 0;
    for (let j = 0; j < n; j++) {
      const a = (sign * 2 * Math.PI * ((k * j) % n)) / n;
      const c = Math.cos(a);
      const s = Math.sin(a);
      sr += re[j] * c - im[j] * s;
      si += re[j] * s + im[j] * c;
    }
    or[k] = sr;
    oi[k] = si;
  }
  return [or, oi];
}

describe('FFTs equal the direct DFT', () => {
  for (const n of [4, 8, 16, 64, 256, 512]) {
    it(`complex, n = ${n}`, () => {
      const r = rng(n);
      const input = Float64Array.from({ length: 2 * n }, () => 2 * r() - 1);
      const out = new Float64Array(2 * n);
      new ComplexFft(n).forward(input, out);
      const [er, ei] = dft(
        input.filter((_, i) => i % 2 === 0),
        input.filter((_, i) => i % 2 === 1),
      );
      let max = 0;
      for (let k = 0; k < n; k++) max = Math.max(max, Math.abs(out[2 * k] - er[k]), Math.abs(out[2 * k + 1] - ei[k]));
      expect(max).toBeLessThan(1e-12 * n);
    });
  }
  for (const n of [8, 16, 512, 1024]) {
    it(`real forward and inverse, n = ${n}`, () => {
      const r = rng(1000 + n);
      const x = Float64Array.from({ length: n }, () => 2 * r() - 1);
      const fft = new RealFft(n);
      const re = new Float64Array(n / 2 + 1);
      const im = new Float64Array(n / 2 + 1);
      fft.forward(x, re, im);
      const [er, ei] = dft(x, new Float64Array(n));
      let max = 0;
      for (let k = 0; k <= n / 2; k++) max = Math.max(max, Math.abs(re[k] - er[k]), Math.abs(im[k] - ei[k]));
      expect(max).toBeLessThan(1e-12 * n);
      const back = new Float64Array(n);
      fft.inverse(re, im, back);
      let maxBack = 0;
      for (let j = 0; j < n; j++) maxBack = Math.max(maxBack, Math.abs(back[j] - x[j]));
      expect(maxBack).toBeLessThan(1e-14 * n);
      // inverse of an arbitrary Hermitian spectrum equals the direct inverse DFT
      const pr = Float64Array.from({ length: n / 2 + 1 }, () => 2 * r() - 1);
      const pi = Float64Array.from({ length: n / 2 + 1 }, (_, k) => (k === 0 || k === n / 2 ? 0 : 2 * r() - 1));
      const fr = new Float64Array(n);
      const fi = new Float64Array(n);
      for (let k = 0; k < n; k++) {
        const kk = k <= n / 2 ? k : n - k;
        fr[k] = pr[kk];
        fi[k] = k <= n / 2 ? pi[kk] : -pi[kk];
      }
      const [dr] = dft(fr, fi, 1);
      fft.inverse(pr, pi, back);
      let maxInv = 0;
      for (let j = 0; j < n; j++) maxInv = Math.max(maxInv, Math.abs(back[j] - dr[j] / n));
      expect(maxInv).toBeLessThan(1e-14 * n);
    });
  }
  it('refuses sizes that are not powers of two', () => {
    expect(() => new ComplexFft(12)).toThrow(/power of two/);
    expect(() => new RealFft(4)).toThrow(/power of two/);
  });
});
