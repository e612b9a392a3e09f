/**
 * The timeline's mouse (pointer) and wheel handling. Drag on an empty lane to
 * create a segment, drag a segment to move it, drag its edge to resize, click
 * to select; drag on the waveform to scrub, Shift+drag there to set a loop
 * range; drag the scrollbar; wheel scrolls, Ctrl+wheel zooms.
 */
import { FPS } from '../contracts';
import type { TimelineHost } from './host';
import { canvasPoint, edgeAt, laneAt, SCROLLBAR, TIMELINE_LAYOUT, timeAt, WAVEFORM } from './view';

type Drag =
  | { kind: 'create'; who: number; t0: number; t1: number }
  | { kind: 'move'; i: number; grab: number; len: number }
  | { kind: 'start' | 'end'; i: number }
  | { kind: 'scrub' }
  | { kind: 'loop'; t0: number; t1: number }
  | { kind: 'scroll'; x0: number; s0: number };

export class TimelinePointer {
  private drag: Drag | null = null;

  constructor(private readonly host: TimelineHost) {
    const c = host.canvas;
    c.addEventListener('pointerdown', (e) => this.down(e));
    c.addEventListener('pointermove', (e) => this.move(e));
    c.addEventListener('pointerup', (e) => this.up(e));
    c.addEventListener('wheel', (e) => this.wheel(e), { passive: false });
  }

  /** The segment being drawn by a drag on a lane, if any. */
  pending(): { who: number; t0: number; t1: number } | null {
    const d = this.drag;
    return d?.kind === 'create' ? { who: d.who, t0: d.t0, t1: d.t1 } : null;
  }

  private down(e: PointerEvent): void {
    const { canvas, editor: ed } = this.host;
    const v = this.host.view();
    if (v.duration <= 0) return;
    const { x, y } = canvasPoint(canvas, e);
    canvas.focus();
    canvas.setPointerCapture?.(e.pointerId);
    const lane = laneAt(y);
    const t = timeAt(v, x);
    if (lane === SCROLLBAR) {
      this.drag = { kind: 'scroll', x0: x, s0: v.scroll };
      return;
    }
    if (lane === WAVEFORM) {
      if (e.shiftKey) this.drag = { kind: 'loop', t0: t, t1: t };
      else {
        this.drag = { kind: 'scrub' };
        this.host.opts.onSeek(t);
      }
      return;
    }
    const segs = ed.segments;
    // edges first (a few pixels either side), then bodies
    const edge = segs.findIndex((s) => s.who === lane && edgeAt(v, s, x) !== null);
    if (edge >= 0) {
      ed.selected = edge;
      ed.beginGesture();
      this.drag = { kind: edgeAt(v, segs[edge], x) ?? 'end', i: edge };
    } else {
      const hit = ed.indexAt(lane, t);
      if (hit >= 0) {
        const s = segs[hit];
        ed.selected = hit;
        ed.beginGesture();
        this.drag = { kind: 'move', i: hit, grab: t - s.start, len: s.end - s.start };
      } else {
        ed.selected = -1;
        const t0 = ed.snap(t);
        this.drag = { kind: 'create', who: lane, t0, t1: t0 };
      }
    }
    this.host.draw();
  }

  private move(e: PointerEvent): void {
    const { canvas, editor: ed } = this.host;
    const v = this.host.view();
    const { x, y } = canvasPoint(canvas, e);
    const d = this.drag;
    if (!d) {
      const lane = laneAt(y);
      const near = lane >= 0 && ed.segments.some((s) => s.who === lane && edgeAt(v, s, x) !== null);
      canvas.style.cursor = near ? 'ew-resize' : lane === WAVEFORM ? 'text' : 'default';
      return;
    }
    const t = timeAt(v, x);
    if (d.kind === 'create') d.t1 = ed.snap(t);
    else if (d.kind === 'scrub') this.host.opts.onSeek(t);
    else if (d.kind === 'loop') d.t1 = t;
    else if (d.kind === 'scroll') {
      this.host.scrollTo(d.s0 + ((x - d.x0) / (v.width - TIMELINE_LAYOUT.labelWidth)) * v.duration, false);
      return;
    } else if (d.kind === 'move') {
      const start = ed.snap(t - d.grab, d.i);
      ed.update(d.i, { start, end: start + d.len });
      d.i = ed.selected;
    } else {
      const s = ed.segments[d.i];
      const at = ed.snap(t, d.i);
      if (d.kind === 'start') ed.update(d.i, { start: Math.min(at, s.end - 1 / FPS) });
      else ed.update(d.i, { end: Math.max(at, s.start + 1 / FPS) });
      d.i = ed.selected;
    }
    this.host.draw();
  }

  private up(e: PointerEvent): void {
    const d = this.drag;
    this.drag = null;
    if (!d) return;
    const ed = this.host.editor;
    const t = timeAt(this.host.view(), canvasPoint(this.host.canvas, e).x);
    if (d.kind === 'create') {
      const t1 = ed.snap(t);
      if (Math.abs(t1 - d.t0) >= 0.1) ed.add(d.who, d.t0, t1);
      else this.host.draw();
    } else if (d.kind === 'loop') {
      const a = Math.min(d.t0, t);
      const b = Math.max(d.t0, t);
      this.host.userLoop(b - a >= 0.2 ? [a, b] : null);
    } else if (d.kind === 'move' || d.kind === 'start' || d.kind === 'end') ed.endGesture();
    else if (d.kind === 'scroll') this.host.scrollTo(this.host.view().scroll, true);
  }

  private wheel(e: WheelEvent): void {
    const v = this.host.view();
    if (v.duration <= 0) return;
    e.preventDefault();
    if (e.ctrlKey || e.metaKey)
      this.host.zoomBy(e.deltaY > 0 ? 1.25 : 0.8, timeAt(v, canvasPoint(this.host.canvas, e).x));
    else this.host.scrollTo(v.scroll + ((e.deltaY + e.deltaX) / 500) * v.span, true);
  }
}
