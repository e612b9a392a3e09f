/**
 * The speaker timeline (a canvas): the waveform and one lane per interlocutor.
 * This class holds the view's state and wires its parts, each in its own module:
 * layout and pixel↔time mapping (view.ts), waveform peaks (peaks.ts), drawing
 * (draw.ts), the mouse (pointer.ts) and the keymap (keys.ts, which lists the
 * keys). Editing goes through SegmentEditor (edit.ts).
 */
import { PEOPLE } from '../contracts';
import type { Segment } from '../motion/marking';
import { drawTimeline } from './draw';
import { SegmentEditor } from './edit';
import type { TimelineHost, TimelineOptions } from './host';
import { KEY_HELP, TimelineKeys } from './keys';
import { computePeaks, NO_PEAKS, type Peaks } from './peaks';
import { TimelinePointer } from './pointer';
import { clampView, TIMELINE_LAYOUT, type TimelineView } from './view';

export { SNAP_DEFAULTS } from './edit';
export type { TimelineOptions } from './host';
export { TIMELINE_LAYOUT } from './view';

export class Timeline {
  readonly editor: SegmentEditor;
  private duration = 0;
  private peaks: Peaks = NO_PEAKS;
  private playhead = 0;
  private loop: [number, number] | null = null;
  /** Visible span: [scroll, scroll + span]. */
  private scroll = 0;
  private span = 0;
  private readonly pointer: TimelinePointer;
  private readonly keys: TimelineKeys;

  constructor(
    readonly canvas: HTMLCanvasElement,
    private readonly opts: TimelineOptions,
  ) {
    this.editor = new SegmentEditor(0, (s) => {
      this.draw();
      opts.onChange(s);
    });
    const { waveHeight, laneHeight, scrollHeight } = TIMELINE_LAYOUT;
    canvas.height = waveHeight + PEOPLE * laneHeight + scrollHeight;
    canvas.tabIndex = 0;
    canvas.setAttribute('role', 'application');
    canvas.setAttribute('aria-label', KEY_HELP);
    const host = this.host();
    this.pointer = new TimelinePointer(host);
    this.keys = new TimelineKeys(host);
  }

  /** The narrow view of this timeline that its pointer and key handlers get. */
  private host(): TimelineHost {
    return {
      canvas: this.canvas,
      editor: this.editor,
      opts: this.opts,
      view: () => this.currentView(),
      scrollTo: (scroll, notify) => {
        this.setView(this.span, scroll);
        if (notify) this.opts.onView?.(this.view.zoom, this.view.scroll);
      },
      zoomBy: (factor, at) => this.zoomBy(factor, at),
      loop: () => this.loop,
      userLoop: (range) => {
        this.setLoop(range);
        this.opts.onLoop(range);
      },
      userSnap: (on) => {
        this.setSnap(on);
        this.opts.onSnap?.(on);
      },
      select: (i) => {
        this.editor.selected = i;
        const s = this.editor.segments[i];
        if (s && (s.start < this.scroll || s.end > this.scroll + this.span))
          this.setView(this.span, s.start - 0.1 * this.span);
        else this.draw();
      },
      draw: () => this.draw(),
    };
  }

  private currentView(): TimelineView {
    return { duration: this.duration, scroll: this.scroll, span: this.span, width: this.canvas.width };
  }

  /** The recording (mono, 16 kHz) and its duration in seconds; shows all of it. */
  setAudio(mono16k: Float32Array, duration: number): void {
    this.duration = duration;
    this.editor.duration = duration;
    this.peaks = computePeaks(mono16k);
    this.setView(0, 0);
  }

  /** zoom = seconds visible (0 = all), scroll = seconds at the left edge. */
  setView(zoom: number, scroll: number): void {
    ({ span: this.span, scroll: this.scroll } = clampView(this.duration, zoom, scroll));
    this.draw();
  }
  get view(): { zoom: number; scroll: number } {
    return { zoom: this.span >= this.duration ? 0 : this.span, scroll: this.scroll };
  }

  zoomBy(factor: number, at = this.playhead): void {
    const span = Math.max(1, Math.min(this.duration, this.span * factor));
    const u = this.span > 0 ? (at - this.scroll) / this.span : 0;
    this.setView(span, at - u * span);
    this.opts.onView?.(this.view.zoom, this.view.scroll);
  }

  setSegments(segs: Segment[], record = false): void {
    this.editor.set(segs, record);
  }
  segments(): Segment[] {
    return this.editor.segments;
  }

  setLoop(range: [number, number] | null): void {
    this.loop = range;
    this.draw();
  }

  setPlayhead(t: number): void {
    this.playhead = t;
    // keep the playhead in view while playing
    if (this.opts.clock().playing && (t < this.scroll || t > this.scroll + this.span))
      this.setView(this.span, t - 0.1 * this.span);
    else this.draw();
  }

  get snapping(): boolean {
    return this.editor.snapping;
  }
  /** Snapping on (SNAP_DEFAULTS: 0.1 s grid, 0.08 s to other edges) or off; does not call `onSnap`. */
  setSnap(on: boolean): void {
    this.editor.setSnapping(on);
    this.draw();
  }

  draw(): void {
    const create = this.pointer.pending();
    drawTimeline(this.canvas, {
      view: this.currentView(),
      peaks: this.peaks,
      segments: this.editor.segments,
      selected: this.editor.selected,
      overlaps: this.editor.overlaps(),
      loop: this.loop,
      playhead: this.playhead,
      colors: this.opts.colors,
      pending: [...(create ? [create] : []), ...this.keys.pending(this.playhead)],
    });
  }
}
