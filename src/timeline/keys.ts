/**
 * The timeline's keymap (the canvas has focus):
 * - hold 1/2/3 while the audio plays to mark that person live (pressed while
 *   paused: a 1 s segment at the playhead);
 * - Tab / Shift+Tab select the next / previous segment; past the last (first)
 *   one, focus moves on to the next (previous) control as usual, so Tab never
 *   traps focus here;
 * - Escape deselects; with nothing selected it leaves the timeline (blur: the
 *   next Tab goes on from here);
 * - ←/→ move the selection 0.1 s (Alt: one frame), Shift+←/→ its end,
 *   Alt+Shift+←/→ its start, ↑/↓ move it to another lane, Delete removes it;
 * - Ctrl+Z / Ctrl+Shift+Z (Ctrl+Y) undo / redo; +/− zoom, 0 shows everything;
 *   S toggles snapping; [ and ] set the loop's in and out points at the
 *   playhead, L clears the loop.
 */
import { FPS, PEOPLE } from '../contracts';
import type { TimelineHost } from './host';

/** The keys, in words, for the canvas's accessible label. */
export const KEY_HELP =
  'Speaker timeline. Hold 1, 2 or 3 while playing to mark who speaks; Tab and Shift+Tab select segments, then move on; ' +
  'arrows move the selected segment; Delete removes it; Ctrl+Z undoes; S toggles snapping; Escape deselects, then leaves.';

export class TimelineKeys {
  /** who → start time, for the keys 1/2/3 held while playing. */
  private readonly live = new Map<number, number>();

  constructor(private readonly host: TimelineHost) {
    const c = host.canvas;
    c.addEventListener('keydown', (e) => {
      if (this.keydown(e)) e.preventDefault();
    });
    c.addEventListener('keyup', (e) => this.keyup(e));
    c.addEventListener('blur', () => this.endLive());
  }

  /** Segments being marked live (keys held): who, from, to `now`. */
  pending(now: number): { who: number; t0: number; t1: number }[] {
    return [...this.live].map(([who, t0]) => ({ who, t0, t1: now }));
  }

  /** Handle one key; true when it was the timeline's (the browser's default is then prevented). */
  keydown(e: KeyboardEvent): boolean {
    const { editor: ed, opts } = this.host;
    const sel = ed.selected;
    const mod = e.ctrlKey || e.metaKey;
    const k = e.key;
    if (mod && (k === 'z' || k === 'Z')) e.shiftKey ? ed.redo() : ed.undo();
    else if (mod && (k === 'y' || k === 'Y')) ed.redo();
    else if (k === 'Tab') return this.tab(e.shiftKey);
    else if (k === 'Escape') return this.escape();
    else if (!mod && ['1', '2', '3'].includes(k)) this.mark(Number(k) - 1, e.repeat);
    else if (k === 'Delete' || k === 'Backspace') {
      if (sel >= 0) ed.remove(sel);
    } else if (k === 'ArrowLeft' || k === 'ArrowRight') {
      if (sel < 0) return false;
      const step = (e.altKey && !e.shiftKey ? 1 / FPS : 0.1) * (k === 'ArrowLeft' ? -1 : 1);
      ed.nudge(sel, step, e.shiftKey ? (e.altKey ? 'start' : 'end') : 'both');
    } else if (k === 'ArrowUp' || k === 'ArrowDown') {
      if (sel < 0) return false;
      const s = ed.segments[sel];
      ed.update(sel, { who: (s.who + (k === 'ArrowUp' ? PEOPLE - 1 : 1)) % PEOPLE });
    } else if (k === '+' || k === '=') this.host.zoomBy(0.5);
    else if (k === '-' || k === '_') this.host.zoomBy(2);
    else if (k === '0') this.host.zoomBy(Infinity);
    else if (!mod && (k === 's' || k === 'S')) this.host.userSnap(!ed.snapping);
    else if (k === '[' || k === ']') this.loopPoint(k === '[', opts.clock().time);
    else if (k === 'l' || k === 'L') this.host.userLoop(null);
    else return false;
    return true;
  }

  /** Tab: the next segment while there is one; at the end focus leaves (not handled), with nothing selected. */
  private tab(back: boolean): boolean {
    const ed = this.host.editor;
    const n = ed.segments.length;
    const next = ed.selected < 0 ? (back ? n - 1 : 0) : ed.selected + (back ? -1 : 1);
    if (n === 0 || next < 0 || next >= n) {
      if (ed.selected >= 0) this.host.select(-1);
      return false;
    }
    this.host.select(next);
    return true;
  }

  /** Escape: deselect; with nothing selected, leave the timeline. */
  private escape(): boolean {
    if (this.host.editor.selected >= 0) this.host.select(-1);
    else this.host.canvas.blur();
    return true;
  }

  private mark(who: number, repeat: boolean): void {
    if (repeat) return;
    const ed = this.host.editor;
    const { time, playing } = this.host.opts.clock();
    if (playing) {
      if (!this.live.has(who)) this.live.set(who, time);
    } else ed.add(who, ed.snap(time), Math.min(ed.duration, ed.snap(time) + 1));
  }

  /** [ or ]: the loop's in or out point at time t (the other end kept, or the recording's). */
  private loopPoint(isIn: boolean, t: number): void {
    const duration = this.host.view().duration;
    const [a, b] = this.host.loop() ?? [0, duration];
    const range: [number, number] = isIn ? [t, b > t ? b : duration] : [a < t ? a : 0, t];
    if (range[1] - range[0] >= 0.2) this.host.userLoop(range);
  }

  private keyup(e: KeyboardEvent): void {
    if (['1', '2', '3'].includes(e.key)) this.finishLive(Number(e.key) - 1);
  }

  private finishLive(who: number): void {
    const t0 = this.live.get(who);
    if (t0 === undefined) return;
    this.live.delete(who);
    const t1 = this.host.opts.clock().time;
    if (t1 - t0 >= 0.1) this.host.editor.add(who, t0, t1);
  }

  /** Focus left while keys were held: what was marked so far becomes segments. */
  private endLive(): void {
    for (const who of [...this.live.keys()]) this.finishLive(who);
  }
}
