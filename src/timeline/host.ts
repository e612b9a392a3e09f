/**
 * What the timeline's pointer and keyboard handlers may see and do: the
 * options the page passes and a narrow view of the Timeline (src/timeline/timeline.ts).
 */
import type { Segment } from '../motion/marking';
import type { SegmentEditor } from './edit';
import type { TimelineView } from './view';

export interface TimelineOptions {
  colors: number[];
  onChange: (segs: Segment[]) => void;
  onSeek: (t: number) => void;
  onLoop: (range: [number, number] | null) => void;
  onView?: (zoom: number, scroll: number) => void;
  /** Called when snapping is switched from the timeline itself (the S key); not by `setSnap`. */
  onSnap?: (on: boolean) => void;
  /** The audio clock and whether it runs (live marking). */
  clock: () => { time: number; playing: boolean };
}

export interface TimelineHost {
  readonly canvas: HTMLCanvasElement;
  readonly editor: SegmentEditor;
  readonly opts: TimelineOptions;
  /** The visible span now. */
  view(): TimelineView;
  /** Scroll to `scroll` seconds keeping the span; `notify`: tell the page (`onView`). */
  scrollTo(scroll: number, notify: boolean): void;
  zoomBy(factor: number, at?: number): void;
  /** The loop range, and setting it as the user did (tells the page, `onLoop`). */
  loop(): [number, number] | null;
  userLoop(range: [number, number] | null): void;
  /** Snapping switched by the user (tells the page, `onSnap`). */
  userSnap(on: boolean): void;
  /** Select segment i (−1: none) and scroll it into view. */
  select(i: number): void;
  draw(): void;
}
