/** The p-quantile of xs (the sample at floor(p·n) of the sorted values); NaN for none. */
export function quantile(xs: readonly number[], p: number): number {
  const s = [...xs].sort((x, y) => x - y);
  return s.length ? s[Math.min(s.length - 1, Math.floor(p * s.length))] : Number.NaN;
}
