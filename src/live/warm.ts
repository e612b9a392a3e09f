/**
 * Warming a WASM model before live audio flows. A fresh onnxruntime-web instance runs its first calls on
 * baseline-compiled code: in headless Chromium on 2 cores the generator's first windows took 221, 149, 98 ms
 * against 5–12 ms once optimised, and Silero's first frames 40–212 ms. Run on the call's first seconds, that
 * backlog put the first turn 2.8–3.2 s behind its speech. Live mode's Worker runs each model on silence until its
 * time per call stops falling, before it says it is ready and the capture starts.
 */
export interface WarmOptions {
  /** At least this many calls, unless the budget runs out first. */
  minRuns: number;
  /** No call starts once this long (ms) has passed: the last one may end a call's time after it. */
  maxMs: number;
  /** Done once this many calls in a row set no new best (by 10 %): it stopped getting faster… */
  patience: number;
  /** …or once a call takes under this (ms): fast enough that the rest does not matter. */
  fastMs: number;
}

/** The generator: one window per call (5–12 ms warm on 2 cores). */
export const WARM_GENERATOR: WarmOptions = { minRuns: 3, maxMs: 3000, patience: 4, fastMs: 30 };
/** Silero: one 32 ms frame per call (about 2 ms warm). */
export const WARM_VAD: WarmOptions = { minRuns: 5, maxMs: 1000, patience: 8, fastMs: 3 };

/** Calls `run` until warm (WarmOptions); returns each call's time (ms). */
export async function warmUp(
  run: () => Promise<unknown>,
  o: WarmOptions,
  now: () => number = () => performance.now(),
): Promise<number[]> {
  const times: number[] = [];
  const start = now();
  let best = Number.POSITIVE_INFINITY;
  let since = 0; // calls since the best
  for (;;) {
    const t = now();
    await run();
    const ms = now() - t;
    times.push(ms);
    if (ms < 0.9 * best) [best, since] = [ms, 0];
    else since++;
    const warm = times.length >= o.minRuns && (ms < o.fastMs || since >= o.patience);
    if (warm || now() - start >= o.maxMs) return times;
  }
}
