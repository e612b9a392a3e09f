/**
 * The speaker marking as an editable document, with no DOM: segments kept
 * sorted and inside [0, duration], same-speaker segments that touch merged,
 * snapping, undo/redo (a drag is one step), and overlaps between speakers
 * found and — on request — resolved. The timeline view and the keyboard
 * commands both edit through this class.
 *
 * Overlaps: the model was trained with one speaker at a time. Overlapping
 * segments of different speakers are allowed while editing (the view hatches
 * them and the page warns); generating passes every marked flag on as it is.
 * `resolveOverlaps()` makes the marking single-speaker: where two speakers
 * overlap, the one who started later takes the floor (the earlier segment is
 * cut there and, if it outlasts the later one, resumes after it).
 */
import { FPS } from '../contracts';
import type { Segment } from '../motion/marking';

/** Segments shorter than one frame vanish. */
export const MIN_SEGMENT = 1 / FPS;

/**
 * Snapping when it is on (the default): edges go to a grid of `stepS` seconds, or to another segment's edge
 * within `toleranceS`. The one place these numbers live (the editor, the S key and the page's checkbox use it).
 */
export const SNAP_DEFAULTS = { stepS: 0.1, toleranceS: 0.08 } as const;

export interface Overlap {
  start: number;
  end: number;
  who: [number, number];
}

const copy = (s: Segment[]) => s.map((x) => ({ ...x }));
/** The same segments in the same order (times within 1 ns). */
export const sameSegments = (a: Segment[] | null | undefined, b: Segment[]): boolean =>
  !!a &&
  a.length === b.length &&
  a.every((s, i) => Math.abs(s.start - b[i].start) < 1e-9 && Math.abs(s.end - b[i].end) < 1e-9 && s.who === b[i].who);

export class SegmentEditor {
  private segs: Segment[] = [];
  private undos: Segment[][] = [];
  private redos: Segment[][] = [];
  private gesture: Segment[] | null = null;
  /** Index of the selected segment, or -1. */
  selected = -1;
  /** Snap step in seconds (0 = off); edges also snap to other segments' edges within `snapTolerance`. */
  snapStep: number = SNAP_DEFAULTS.stepS;
  snapTolerance: number = SNAP_DEFAULTS.toleranceS;

  constructor(
    public duration = 0,
    private readonly onChange: (segs: Segment[]) => void = () => {},
  ) {}

  get segments(): Segment[] {
    return copy(this.segs);
  }
  /** Whether snapping is on. */
  get snapping(): boolean {
    return this.snapStep > 0;
  }
  /** Snapping on (SNAP_DEFAULTS) or off. */
  setSnapping(on: boolean): void {
    this.snapStep = on ? SNAP_DEFAULTS.stepS : 0;
    this.snapTolerance = on ? SNAP_DEFAULTS.toleranceS : 0;
  }
  get canUndo(): boolean {
    return this.undos.length > 0;
  }
  get canRedo(): boolean {
    return this.redos.length > 0;
  }

  /** Replace everything (import, restore). `record` = false: no undo step (a fresh document). */
  set(segs: Segment[], record = true): void {
    if (record) this.push();
    else {
      this.undos = [];
      this.redos = [];
    }
    this.segs = this.normalize(copy(segs));
    this.selected = -1;
    this.emit();
  }

  add(who: number, start: number, end: number): number {
    this.push();
    const seg = { who, start: Math.min(start, end), end: Math.max(start, end) };
    this.segs.push(seg);
    this.segs = this.normalize(this.segs);
    this.selected = this.indexAt(who, (seg.start + seg.end) / 2);
    this.emit();
    return this.selected;
  }

  remove(i: number): void {
    if (i < 0 || i >= this.segs.length) return;
    this.push();
    this.segs.splice(i, 1);
    this.selected = -1;
    this.emit();
  }

  /** Change one segment (move, resize, reassign). Inside a gesture no undo step is pushed per call. */
  update(i: number, patch: Partial<Segment>): void {
    if (i < 0 || i >= this.segs.length) return;
    if (!this.gesture) this.push();
    const s = { ...this.segs[i], ...patch };
    const len = s.end - s.start;
    if (patch.start !== undefined && patch.end !== undefined) {
      // a move keeps the length, clamped as a whole
      s.start = Math.max(0, Math.min(this.duration - len, s.start));
      s.end = s.start + len;
    }
    this.segs[i] = s;
    const mid = (s.start + s.end) / 2;
    this.segs = this.normalize(this.segs, !!this.gesture);
    this.selected = this.indexAt(s.who, mid);
    this.emit();
  }

  /** Move segment i by dt seconds (keyboard). */
  nudge(i: number, dt: number, edge: 'both' | 'start' | 'end' = 'both'): void {
    const s = this.segs[i];
    if (!s) return;
    if (edge === 'both') this.update(i, { start: s.start + dt, end: s.end + dt });
    else if (edge === 'start') this.update(i, { start: Math.min(s.end - MIN_SEGMENT, s.start + dt) });
    else this.update(i, { end: Math.max(s.start + MIN_SEGMENT, s.end + dt) });
  }

  /** Start a drag: the updates until endGesture() form one undo step. */
  beginGesture(): void {
    this.gesture = copy(this.segs);
  }
  endGesture(): void {
    if (!this.gesture) return;
    const before = this.gesture;
    this.gesture = null;
    this.segs = this.normalize(this.segs);
    if (!sameSegments(before, this.segs)) {
      this.undos.push(before);
      this.redos = [];
    }
    this.emit();
  }

  undo(): void {
    const prev = this.undos.pop();
    if (!prev) return;
    this.redos.push(copy(this.segs));
    this.segs = prev;
    this.selected = -1;
    this.emit();
  }
  redo(): void {
    const next = this.redos.pop();
    if (!next) return;
    this.undos.push(copy(this.segs));
    this.segs = next;
    this.selected = -1;
    this.emit();
  }

  /** The segment of `who` containing t, or -1. */
  indexAt(who: number, t: number): number {
    return this.segs.findIndex((s) => s.who === who && s.start <= t && t <= s.end);
  }

  /** t snapped to the other segments' edges (within tolerance) or else to the grid. */
  snap(t: number, exclude = -1): number {
    let best = t;
    let bestD = this.snapTolerance;
    this.segs.forEach((s, i) => {
      if (i === exclude) return;
      for (const e of [s.start, s.end]) {
        const d = Math.abs(e - t);
        if (d < bestD) {
          bestD = d;
          best = e;
        }
      }
    });
    if (best === t && this.snapStep > 0) best = Math.round(t / this.snapStep) * this.snapStep;
    return Math.max(0, Math.min(this.duration, best));
  }

  /** Intervals where two different speakers are marked at once. */
  overlaps(): Overlap[] {
    const out: Overlap[] = [];
    for (let i = 0; i < this.segs.length; i++)
      for (let j = i + 1; j < this.segs.length; j++) {
        const a = this.segs[i];
        const b = this.segs[j];
        if (b.start >= a.end) break;
        if (a.who !== b.who) out.push({ start: b.start, end: Math.min(a.end, b.end), who: [a.who, b.who] });
      }
    return out;
  }

  /** One speaker at a time: whoever starts later takes the floor while they speak. */
  resolveOverlaps(): number {
    const n = this.overlaps().length;
    if (n === 0) return 0;
    this.push();
    let segs = copy(this.segs);
    for (let guard = 0; guard < 1000; guard++) {
      let changed = false;
      for (let i = 0; i < segs.length && !changed; i++)
        for (let j = i + 1; j < segs.length && !changed; j++) {
          const a = segs[i];
          const b = segs[j];
          if (b.start >= a.end) break;
          if (a.who === b.who) continue;
          const rest = a.end > b.end ? { who: a.who, start: b.end, end: a.end } : null;
          a.end = b.start;
          if (rest) segs.push(rest);
          segs = this.normalize(segs);
          changed = true;
        }
      if (!changed) break;
    }
    this.segs = segs;
    this.selected = -1;
    this.emit();
    return n;
  }

  private push(): void {
    if (this.gesture) return;
    this.undos.push(copy(this.segs));
    if (this.undos.length > 500) this.undos.shift();
    this.redos = [];
  }

  private emit(): void {
    this.onChange(this.segments);
  }

  /** Clamp to [0, duration], sort, drop slivers; merge same-speaker overlaps unless mid-gesture. */
  private normalize(segs: Segment[], keepSeparate = false): Segment[] {
    const d = this.duration > 0 ? this.duration : Infinity;
    const out: Segment[] = [];
    const sorted = segs
      .map((s) => ({ who: s.who, start: Math.max(0, Math.min(d, s.start)), end: Math.max(0, Math.min(d, s.end)) }))
      .map((s) => (s.end < s.start ? { ...s, start: s.end, end: s.start } : s))
      .filter((s) => s.end - s.start >= MIN_SEGMENT - 1e-9)
      .sort((a, b) => a.start - b.start || a.who - b.who);
    for (const s of sorted) {
      const prev = keepSeparate ? undefined : [...out].reverse().find((o) => o.who === s.who);
      if (prev && s.start <= prev.end + 1e-9) prev.end = Math.max(prev.end, s.end);
      else out.push(s);
    }
    return out.sort((a, b) => a.start - b.start || a.who - b.who);
  }
}
