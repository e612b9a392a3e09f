/**
 * The speaker timeline (a canvas): the waveform and one lane per interlocutor.
 *
 * Over 400 lines, knowingly for now: it still holds drawing, pointer handling, the keymap and the waveform
 * peaks; splitting them is issue 12 ("Shape"), which owns that refactor. Issue 11 did not change this file.
 *
 * Mouse: drag on an empty lane to create a segment, drag a segment to move it,
 * drag its edge to resize, click to select; drag on the waveform to scrub,
 * Shift+drag there to set a loop range; wheel scrolls, Ctrl+wheel zooms.
 * Keyboard (timeline focused): hold 1/2/3 while the audio plays to mark that
 * person live (press while paused: a 1 s segment at the playhead); ←/→ move
 * the selection (Alt: one frame), Shift+←/→ its end, Alt+Shift+←/→ its start,
 * ↑/↓ move it to another lane, Delete removes it, Tab / Shift+Tab select the
 * next / previous segment, Ctrl+Z / Ctrl+Shift+Z (Ctrl+Y) undo / redo,
 * +/− zoom, 0 shows everything, S toggles snapping, [ and ] set the loop's
 * in and out points at the playhead, L clears the loop.
 * Editing goes through SegmentEditor (src/timeline/edit.ts).
 */
import { FPS, PEOPLE } from '../contracts';
import type { Segment } from '../motion/marking';
import { SegmentEditor } from './edit';

export interface TimelineOptions {
  colors: number[];
  onChange: (segs: Segment[]) => void;
  onSeek: (t: number) => void;
  onLoop: (range: [number, number] | null) => void;
  onView?: (zoom: number, scroll: number) => void;
  /** The audio clock and whether it runs (live marking). */
  clock: () => { time: number; playing: boolean };
}

/** Canvas layout in canvas pixels (the tests use it to aim the mouse). */
export const TIMELINE_LAYOUT = { waveHeight: 52, laneHeight: 30, labelWidth: 30, scrollHeight: 8 };
const { waveHeight: WAVE_H, laneHeight: LANE_H, labelWidth: LABEL_W, scrollHeight: SCROLL_H } = TIMELINE_LAYOUT;
const EDGE_PX = 6;
const BLOCK = 256; // samples per waveform peak block
const hex = (c: number) => `#${c.toString(16).padStart(6, '0')}`;

type Drag =
  | { kind: 'create'; who: number; t0: number; t1: number }
  | { kind: 'move'; i: number; grab: number; len: number }
  | { kind: 'start' | 'end'; i: number }
  | { kind: 'scrub' }
  | { kind: 'loop'; t0: number; t1: number }
  | { kind: 'scroll'; x0: number; s0: number };

export class Timeline {
  readonly editor: SegmentEditor;
  private duration = 0;
  private blocks = new Float32Array(0); // max |x| per BLOCK samples
  private blockRate = 16000 / BLOCK;
  private playhead = 0;
  private drag: Drag | null = null;
  private live = new Map<number, number>(); // who → start time, keys held while playing
  private loop: [number, number] | null = null;
  /** Visible span: [scroll, scroll + span]. */
  private scroll = 0;
  private span = 0;

  constructor(
    readonly canvas: HTMLCanvasElement,
    private readonly opts: TimelineOptions,
  ) {
    this.editor = new SegmentEditor(0, (s) => {
      this.draw();
      opts.onChange(s);
    });
    canvas.height = WAVE_H + PEOPLE * LANE_H + SCROLL_H;
    canvas.tabIndex = 0;
    canvas.setAttribute('role', 'application');
    canvas.setAttribute(
      'aria-label',
      'Speaker timeline. Hold 1, 2 or 3 while playing to mark who speaks; arrows move the selected segment; Delete removes it; Ctrl+Z undoes.',
    );
    canvas.addEventListener('pointerdown', (e) => this.down(e));
    canvas.addEventListener('pointermove', (e) => this.move(e));
    canvas.addEventListener('pointerup', (e) => this.up(e));
    canvas.addEventListener('wheel', (e) => this.wheel(e), { passive: false });
    canvas.addEventListener('keydown', (e) => this.keydown(e));
    canvas.addEventListener('keyup', (e) => this.keyup(e));
    canvas.addEventListener('blur', () => this.endLive());
  }

  setAudio(mono16k: Float32Array, duration: number): void {
    this.duration = duration;
    this.editor.duration = duration;
    const n = Math.ceil(mono16k.length / BLOCK);
    this.blocks = new Float32Array(n);
    for (let b = 0; b < n; b++) {
      let m = 0;
      const end = Math.min(mono16k.length, (b + 1) * BLOCK);
      for (let j = b * BLOCK; j < end; j++) {
        const v = Math.abs(mono16k[j]);
        if (v > m) m = v;
      }
      this.blocks[b] = m;
    }
    this.setView(0, 0);
  }

  /** zoom = seconds visible (0 = all), scroll = seconds at the left edge. */
  setView(zoom: number, scroll: number): void {
    this.span = zoom > 0 ? Math.min(zoom, this.duration) : this.duration;
    this.span = Math.max(Math.min(this.duration, 1), this.span);
    this.scroll = Math.max(0, Math.min(this.duration - this.span, scroll));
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

  private x2t(x: number): number {
    const w = this.canvas.width - LABEL_W;
    return Math.max(0, Math.min(this.duration, this.scroll + ((x - LABEL_W) / w) * this.span));
  }
  private t2x(t: number): number {
    return LABEL_W + (this.span > 0 ? ((t - this.scroll) / this.span) * (this.canvas.width - LABEL_W) : 0);
  }
  private pos(e: PointerEvent | WheelEvent): { x: number; y: number } {
    const r = this.canvas.getBoundingClientRect();
    return {
      x: ((e.clientX - r.left) * this.canvas.width) / r.width,
      y: ((e.clientY - r.top) * this.canvas.height) / r.height,
    };
  }
  private lane(y: number): number {
    return y < WAVE_H ? -1 : y >= WAVE_H + PEOPLE * LANE_H ? -2 : Math.floor((y - WAVE_H) / LANE_H);
  }

  private down(e: PointerEvent): void {
    if (this.duration <= 0) return;
    const { x, y } = this.pos(e);
    this.canvas.focus();
    this.canvas.setPointerCapture?.(e.pointerId);
    const lane = this.lane(y);
    const t = this.x2t(x);
    if (lane === -2) {
      this.drag = { kind: 'scroll', x0: x, s0: this.scroll };
      return;
    }
    if (lane === -1) {
      if (e.shiftKey) this.drag = { kind: 'loop', t0: t, t1: t };
      else {
        this.drag = { kind: 'scrub' };
        this.opts.onSeek(t);
      }
      return;
    }
    const segs = this.editor.segments;
    // edges first (a few pixels either side), then bodies
    const edge = segs.findIndex(
      (s) => s.who === lane && (Math.abs(this.t2x(s.start) - x) <= EDGE_PX || Math.abs(this.t2x(s.end) - x) <= EDGE_PX),
    );
    if (edge >= 0) {
      const s = segs[edge];
      this.editor.selected = edge;
      this.editor.beginGesture();
      this.drag = { kind: Math.abs(this.t2x(s.start) - x) <= Math.abs(this.t2x(s.end) - x) ? 'start' : 'end', i: edge };
      this.draw();
      return;
    }
    const hit = this.editor.indexAt(lane, t);
    if (hit >= 0) {
      const s = segs[hit];
      this.editor.selected = hit;
      this.editor.beginGesture();
      this.drag = { kind: 'move', i: hit, grab: t - s.start, len: s.end - s.start };
      this.draw();
      return;
    }
    this.editor.selected = -1;
    const t0 = this.editor.snap(t);
    this.drag = { kind: 'create', who: lane, t0, t1: t0 };
    this.draw();
  }

  private move(e: PointerEvent): void {
    const d = this.drag;
    if (!d) {
      const { x, y } = this.pos(e);
      const lane = this.lane(y);
      const near =
        lane >= 0 &&
        this.editor.segments.some(
          (s) =>
            s.who === lane && (Math.abs(this.t2x(s.start) - x) <= EDGE_PX || Math.abs(this.t2x(s.end) - x) <= EDGE_PX),
        );
      this.canvas.style.cursor = near ? 'ew-resize' : lane === -1 ? 'text' : 'default';
      return;
    }
    const { x } = this.pos(e);
    const t = this.x2t(x);
    if (d.kind === 'create') d.t1 = this.editor.snap(t);
    else if (d.kind === 'scrub') this.opts.onSeek(t);
    else if (d.kind === 'loop') d.t1 = t;
    else if (d.kind === 'scroll')
      this.setView(this.span, d.s0 + ((x - d.x0) / (this.canvas.width - LABEL_W)) * this.duration);
    else if (d.kind === 'move') {
      const start = this.editor.snap(t - d.grab, d.i);
      this.editor.update(d.i, { start, end: start + d.len });
      d.i = this.editor.selected;
    } else {
      const s = this.editor.segments[d.i];
      const v = this.editor.snap(t, d.i);
      if (d.kind === 'start') this.editor.update(d.i, { start: Math.min(v, s.end - 1 / FPS) });
      else this.editor.update(d.i, { end: Math.max(v, s.start + 1 / FPS) });
      d.i = this.editor.selected;
    }
    this.draw();
  }

  private up(e: PointerEvent): void {
    const d = this.drag;
    this.drag = null;
    if (!d) return;
    const t = this.x2t(this.pos(e).x);
    if (d.kind === 'create') {
      const t1 = this.editor.snap(t);
      if (Math.abs(t1 - d.t0) >= 0.1) this.editor.add(d.who, d.t0, t1);
      else this.draw();
    } else if (d.kind === 'loop') {
      const a = Math.min(d.t0, t);
      const b = Math.max(d.t0, t);
      this.loop = b - a >= 0.2 ? [a, b] : null;
      this.opts.onLoop(this.loop);
      this.draw();
    } else if (d.kind === 'move' || d.kind === 'start' || d.kind === 'end') this.editor.endGesture();
    else if (d.kind === 'scroll') this.opts.onView?.(this.view.zoom, this.view.scroll);
  }

  private wheel(e: WheelEvent): void {
    if (this.duration <= 0) return;
    e.preventDefault();
    if (e.ctrlKey || e.metaKey) this.zoomBy(e.deltaY > 0 ? 1.25 : 0.8, this.x2t(this.pos(e).x));
    else {
      this.setView(this.span, this.scroll + ((e.deltaY + e.deltaX) / 500) * this.span);
      this.opts.onView?.(this.view.zoom, this.view.scroll);
    }
  }

  private keydown(e: KeyboardEvent): void {
    const ed = this.editor;
    const sel = ed.selected;
    const mod = e.ctrlKey || e.metaKey;
    const k = e.key;
    let handled = true;
    if (mod && (k === 'z' || k === 'Z')) e.shiftKey ? ed.redo() : ed.undo();
    else if (mod && (k === 'y' || k === 'Y')) ed.redo();
    else if (!mod && ['1', '2', '3'].includes(k)) {
      const who = Number(k) - 1;
      const { time, playing } = this.opts.clock();
      if (playing) {
        if (!e.repeat && !this.live.has(who)) this.live.set(who, time);
      } else if (!e.repeat) ed.add(who, ed.snap(time), Math.min(this.duration, ed.snap(time) + 1));
    } else if (k === 'Delete' || k === 'Backspace') {
      if (sel >= 0) ed.remove(sel);
    } else if (k === 'ArrowLeft' || k === 'ArrowRight') {
      if (sel < 0) handled = false;
      else {
        const step = (e.altKey && !e.shiftKey ? 1 / FPS : 0.1) * (k === 'ArrowLeft' ? -1 : 1);
        ed.nudge(sel, step, e.shiftKey ? (e.altKey ? 'start' : 'end') : 'both');
      }
    } else if (k === 'ArrowUp' || k === 'ArrowDown') {
      if (sel < 0) handled = false;
      else {
        const s = ed.segments[sel];
        ed.update(sel, { who: (s.who + (k === 'ArrowUp' ? PEOPLE - 1 : 1)) % PEOPLE });
      }
    } else if (k === 'Tab') {
      const n = ed.segments.length;
      if (n === 0) handled = false;
      else {
        ed.selected = sel < 0 ? (e.shiftKey ? n - 1 : 0) : (sel + (e.shiftKey ? n - 1 : 1)) % n;
        const s = ed.segments[ed.selected];
        if (s.start < this.scroll || s.end > this.scroll + this.span)
          this.setView(this.span, s.start - 0.1 * this.span);
        this.draw();
      }
    } else if (k === '+' || k === '=') this.zoomBy(0.5);
    else if (k === '-' || k === '_') this.zoomBy(2);
    else if (k === '0') this.zoomBy(Infinity);
    else if (k === 's' || k === 'S') {
      ed.snapStep = ed.snapStep > 0 ? 0 : 0.1;
      ed.snapTolerance = ed.snapStep > 0 ? 0.08 : 0;
      this.draw();
    } else if (k === '[' || k === ']') {
      // loop in / out points at the playhead
      const t = this.opts.clock().time;
      const [a, b] = this.loop ?? [0, this.duration];
      const range: [number, number] = k === '[' ? [t, b > t ? b : this.duration] : [a < t ? a : 0, t];
      if (range[1] - range[0] >= 0.2) {
        this.loop = range;
        this.opts.onLoop(range);
        this.draw();
      }
    } else if (k === 'l' || k === 'L') {
      this.loop = null;
      this.opts.onLoop(null);
      this.draw();
    } else handled = false;
    if (handled) e.preventDefault();
  }

  private keyup(e: KeyboardEvent): void {
    if (['1', '2', '3'].includes(e.key)) this.finishLive(Number(e.key) - 1);
  }

  private finishLive(who: number): void {
    const t0 = this.live.get(who);
    if (t0 === undefined) return;
    this.live.delete(who);
    const t1 = this.opts.clock().time;
    if (t1 - t0 >= 0.1) this.editor.add(who, t0, t1);
  }

  private endLive(): void {
    for (const who of [...this.live.keys()]) this.finishLive(who);
  }

  get snapping(): boolean {
    return this.editor.snapStep > 0;
  }

  draw(): void {
    const g = this.canvas.getContext('2d');
    if (!g) return;
    const { width, height } = this.canvas;
    g.fillStyle = '#151a24';
    g.fillRect(0, 0, width, height);
    const w = width - LABEL_W;
    // waveform: max of the blocks under each pixel
    g.fillStyle = '#6b7a99';
    const mid = WAVE_H / 2;
    if (this.span > 0 && this.blocks.length) {
      for (let i = 0; i < w; i++) {
        const b0 = Math.floor((this.scroll + (i / w) * this.span) * this.blockRate);
        const b1 = Math.max(b0 + 1, Math.floor((this.scroll + ((i + 1) / w) * this.span) * this.blockRate));
        let m = 0;
        for (let b = b0; b < b1 && b < this.blocks.length; b++) if (this.blocks[b] > m) m = this.blocks[b];
        const h = Math.max(1, m * (WAVE_H - 8));
        g.fillRect(LABEL_W + i, mid - h / 2, 1, h);
      }
      // seconds ticks
      const step = [0.5, 1, 2, 5, 10, 30, 60, 120, 300, 600].find((s) => (s / this.span) * w >= 60) ?? 600;
      g.fillStyle = '#8792a8';
      g.font = '10px system-ui, sans-serif';
      for (let s = Math.ceil(this.scroll / step) * step; s <= this.scroll + this.span; s += step) {
        const x = this.t2x(s);
        g.fillRect(x, 0, 1, 4);
        const m = Math.floor(s / 60);
        g.fillText(
          m ? `${m}:${(s % 60).toFixed(step < 1 ? 1 : 0).padStart(2, '0')}` : `${s.toFixed(step < 1 ? 1 : 0)}s`,
          x + 2,
          11,
        );
      }
    }
    if (this.loop) {
      g.fillStyle = 'rgba(120,170,255,0.18)';
      g.fillRect(this.t2x(this.loop[0]), 0, this.t2x(this.loop[1]) - this.t2x(this.loop[0]), height - SCROLL_H);
    }
    const segs = this.editor.segments;
    for (let p = 0; p < PEOPLE; p++) {
      const y = WAVE_H + p * LANE_H;
      g.fillStyle = p % 2 ? '#1b2130' : '#1f2636';
      g.fillRect(0, y, width, LANE_H);
      g.fillStyle = hex(this.opts.colors[p]);
      g.font = '12px system-ui, sans-serif';
      g.fillText(`P${p + 1}`, 5, y + LANE_H / 2 + 4);
      segs.forEach((s, i) => {
        if (s.who !== p) return;
        const x0 = this.t2x(s.start);
        const x1 = this.t2x(s.end);
        if (x1 < LABEL_W || x0 > width) return;
        g.globalAlpha = i === this.editor.selected ? 1 : 0.72;
        g.fillStyle = hex(this.opts.colors[p]);
        g.fillRect(Math.max(LABEL_W, x0), y + 4, Math.max(2, x1 - Math.max(LABEL_W, x0)), LANE_H - 8);
        g.globalAlpha = 1;
        if (i === this.editor.selected) {
          g.strokeStyle = '#ffffff';
          g.lineWidth = 2;
          g.strokeRect(x0, y + 4, Math.max(2, x1 - x0), LANE_H - 8);
        }
      });
      const pending: [number, number][] = [];
      if (this.drag?.kind === 'create' && this.drag.who === p) pending.push([this.drag.t0, this.drag.t1]);
      const lt = this.live.get(p);
      if (lt !== undefined) pending.push([lt, this.playhead]);
      for (const [a, b] of pending) {
        g.globalAlpha = 0.45;
        g.fillStyle = hex(this.opts.colors[p]);
        g.fillRect(this.t2x(Math.min(a, b)), y + 4, Math.abs(this.t2x(b) - this.t2x(a)), LANE_H - 8);
        g.globalAlpha = 1;
      }
    }
    // overlaps: red hatching over both lanes
    g.strokeStyle = 'rgba(255,80,80,0.9)';
    g.lineWidth = 1;
    for (const o of this.editor.overlaps()) {
      const x0 = this.t2x(o.start);
      const x1 = this.t2x(o.end);
      for (const who of o.who) {
        const y = WAVE_H + who * LANE_H + 4;
        g.save();
        g.beginPath();
        g.rect(x0, y, x1 - x0, LANE_H - 8);
        g.clip();
        for (let x = x0 - LANE_H; x < x1; x += 6) {
          g.beginPath();
          g.moveTo(x, y + LANE_H - 8);
          g.lineTo(x + LANE_H - 8, y);
          g.stroke();
        }
        g.restore();
      }
    }
    // scrollbar
    const sy = height - SCROLL_H;
    g.fillStyle = '#10141c';
    g.fillRect(LABEL_W, sy, w, SCROLL_H);
    if (this.duration > 0) {
      g.fillStyle = '#4a5670';
      g.fillRect(
        LABEL_W + (this.scroll / this.duration) * w,
        sy + 1,
        Math.max(6, (this.span / this.duration) * w),
        SCROLL_H - 2,
      );
    }
    g.fillStyle = '#ffffff';
    const px = this.t2x(this.playhead);
    if (px >= LABEL_W && px <= width) g.fillRect(px, 0, 1.5, height - SCROLL_H);
  }
}
