/** Live mode's display delay (src/live/display-delay.ts) on lags measured in `npm run bench:live`. */
import { expect, it } from 'vitest';
import { DisplayDelay, STARTUP_MS } from '../../src/live/display-delay';

const MSG_MS = 67; // a message every two frames

function run(lags: number[]): number[] {
  const d = new DisplayDelay();
  return lags.map((lag, i) => d.update(lag, 1000 + i * MSG_MS));
}

it("a call's start-up lag does not hold the delay up at its first turn", () => {
  // the stage drawn in software WebGL: 8 frames late at the start, 1.2–3.6 afterwards (bench:live)
  const lags = [1.9, 8.0, 6.0, 4.0, 2.0, 3.6, 1.6, 3.5, 1.5, 3.2, 1.2, 3.0, 4.3, 2.3];
  const d = run(lags);
  const firstTurn = d[Math.round(600 / MSG_MS)]; // the sample's first turn starts 0.6 s into the call
  expect(firstTurn).toBeLessThan(4); // the worst lag since start-up (3.2, that message's) plus half a frame, nearly
  expect(firstTurn).toBeGreaterThan(3.2); // not below it
  expect(d[3]).toBeLessThan(d[2]); // followed, not held: down as soon as the lag is
  expect(d[6]).toBeLessThan(4.5);
});

it('after start-up it holds the worst recent lag, rising fast and falling slowly', () => {
  const startup = Math.ceil(STARTUP_MS / MSG_MS);
  const lags = [...Array(startup).fill(1), ...Array(30).fill(1), 6, ...Array(60).fill(1)];
  const d = run(lags);
  const spike = startup + 30;
  expect(d[spike]).toBeGreaterThan(3.5); // half way to 6.5 in one message
  expect(d[spike + 1]).toBeGreaterThan(d[spike]); // then on up while the window holds it
  expect(Math.min(...d.slice(spike, spike + 20))).toBeGreaterThan(3.5); // held for the window
  expect(d[spike + 40]).toBeLessThan(d[spike + 20]); // let down slowly afterwards
  expect(d[spike + 40]).toBeGreaterThan(1.5);
  expect(d[startup + 29]).toBeCloseTo(1.5, 1); // a steady lag of 1 frame: shown 1.5 frames behind
});
