/**
 * Which generator windows need computing: windows are keyed by their start
 * frame and the marking inside them, so editing the marking regenerates only
 * the windows it touches (features are fixed for one recording; a new
 * recording gets a new cache). Pure; the client owns one per recording.
 */
import { MOTION_DIM, PEOPLE, WINDOW } from '../contracts';
import { planWindows } from './windows';

export class WindowCache {
  private readonly outputs = new Map<number, { key: string; data: Float32Array }>();

  constructor(
    readonly frames: number,
    readonly hop: number,
  ) {}

  /** The key of the window at `start`: its marking flags (padded windows included). */
  static key(marking: Float32Array, frames: number, start: number): string {
    const n = Math.min(WINDOW, frames - start);
    let s = '';
    for (let i = 0; i < n * PEOPLE; i++) s += marking[start * PEOPLE + i] > 0.5 ? '1' : '0';
    return s;
  }

  /** All window starts, and those whose output is missing or stale for this marking. */
  plan(marking: Float32Array): { starts: number[]; missing: number[]; keys: Map<number, string> } {
    const starts = planWindows(this.frames, WINDOW, this.hop);
    const keys = new Map(starts.map((s) => [s, WindowCache.key(marking, this.frames, s)] as const));
    const missing = starts.filter((s) => this.outputs.get(s)?.key !== keys.get(s));
    return { starts, missing, keys };
  }

  put(start: number, key: string, data: Float32Array): void {
    if (data.length !== WINDOW * MOTION_DIM) throw new Error('WindowCache.put: a window is 120 × 132 values');
    this.outputs.set(start, { key, data });
  }

  /**
   * The leading run of windows whose outputs match `keys` (the cached arrays
   * themselves, [120 × 132] each, not copied), and n. Stops at the first
   * missing window.
   */
  leading(starts: number[], keys: Map<number, string>): { windows: Float32Array[]; count: number } {
    const windows: Float32Array[] = [];
    for (const s of starts) {
      const o = this.outputs.get(s);
      if (o?.key !== keys.get(s)) break;
      windows.push(o!.data);
    }
    return { windows, count: windows.length };
  }
}
