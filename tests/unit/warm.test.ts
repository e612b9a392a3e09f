import { expect, it } from 'vitest';
import { WARM_GENERATOR, warmUp } from '../../src/live/warm';

/** A model whose calls take `times` ms in turn (the last one from then on), on a fake clock. */
function model(times: number[]) {
  let clock = 0;
  let calls = 0;
  return {
    now: () => clock,
    run: async () => {
      clock += times[Math.min(calls++, times.length - 1)];
    },
    calls: () => calls,
  };
}

it('runs a model until it is fast: the browser generator measured on 2 cores', async () => {
  const m = model([221, 149, 98, 101, 85, 56, 65, 20, 21]);
  const times = await warmUp(m.run, WARM_GENERATOR, m.now);
  expect(times).toEqual([221, 149, 98, 101, 85, 56, 65, 20]);
});

it('stops once the calls stop getting faster, on a machine where a warm call is slow', async () => {
  const m = model([400, 200, 120, 118, 125, 119, 121, 50]);
  const times = await warmUp(m.run, WARM_GENERATOR, m.now);
  expect(times).toEqual([400, 200, 120, 118, 125, 119, 121]); // no new best (by 10 %) in the last 4
});

it('starts no call once its budget is spent, and runs at least its minimum when calls are fast', async () => {
  const slow = model([900]);
  expect((await warmUp(slow.run, WARM_GENERATOR, slow.now)).length).toBe(4); // the 4th started at 2700 ms
  const fast = model([1]);
  expect((await warmUp(fast.run, WARM_GENERATOR, fast.now)).length).toBe(WARM_GENERATOR.minRuns);
});
