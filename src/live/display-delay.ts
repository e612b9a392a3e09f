/**
 * How far behind the audio heard live mode shows its pose, in frames: enough that the newest frame has nearly always
 * arrived (playback smooth, no pose held while the next frames are late), no more. It follows the worst lag of the
 * last WINDOW messages plus half a frame, rising fast and falling slowly (a late frame is a visible hold; a shorter
 * delay is only a few ms faster). In the first STARTUP_MS of a call it follows the lag itself both ways: the call's
 * first messages arrive late while the page sets the call up (8 frames here with the stage drawn in software WebGL,
 * against 1.5–3.5 afterwards). Held for a window and let down slowly, that start-up lag made the call's first turn
 * be seen ~150–300 ms late.
 */
export const STARTUP_MS = 500;
const WINDOW = 20;
const RISE = 0.5;
const FALL = 0.05;

export class DisplayDelay {
  private delay = 1;
  private readonly lags: number[] = [];
  private start = -1;

  /** A message's lag (frames of the newest frame behind the audio heard) at `now` (ms); returns the new delay. */
  update(lag: number, now: number): number {
    if (this.start < 0) this.start = now;
    if (now - this.start < STARTUP_MS) {
      this.delay += (Math.max(1, lag + 0.5) - this.delay) * RISE;
      return this.delay;
    }
    this.lags.push(lag);
    if (this.lags.length > WINDOW) this.lags.shift();
    const target = Math.max(1, Math.max(...this.lags) + 0.5);
    this.delay += (target - this.delay) * (target > this.delay ? RISE : FALL);
    return this.delay;
  }

  /** The delay now (frames). */
  get frames(): number {
    return this.delay;
  }
}
