/**
 * A minimal speaker timeline on a canvas: the waveform and one lane per
 * interlocutor. Drag on a lane to create a segment; click a segment to select
 * it; Delete/Backspace removes the selection. Emits the segments on change.
 */
import { PEOPLE } from '../contracts';
import type { Segment } from '../motion/marking';

export interface TimelineOptions {
  colors: number[];
  onChange: (segs: Segment[]) => void;
  onSeek: (t: number) => void;
}

const WAVE_H = 48;
const LANE_H = 30;
const LABEL_W = 28;

export class Timeline {
  private segs: Segment[] = [];
  private duration = 0;
  private peaks: Float32Array = new Float32Array(0);
  private playhead = 0;
  private selected = -1;
  private drag: { who: number; t0: number; t1: number } | null = null;

  constructor(readonly canvas: HTMLCanvasElement, private readonly opts: TimelineOptions) {
    canvas.height = WAVE_H + PEOPLE * LANE_H;
    canvas.tabIndex = 0;
    canvas.setAttribute('role', 'application');
    canvas.setAttribute('aria-label', 'Speaker timeline: drag on a lane to mark who speaks; Delete removes the selected segment');
    canvas.addEventListener('pointerdown', (e) => this.down(e));
    canvas.addEventListener('pointermove', (e) => this.move(e));
    canvas.addEventListener('pointerup', (e) => this.up(e));
    canvas.addEventListener('keydown', (e) => {
      if ((e.key === 'Delete' || e.key === 'Backspace') && this.selected >= 0) {
        this.segs.splice(this.selected, 1);
        this.selected = -1;
        this.changed();
        e.preventDefault();
      }
    });
  }

  setAudio(mono: Float32Array, duration: number): void {
    this.duration = duration;
    const w = Math.max(1, this.canvas.width - LABEL_W);
    this.peaks = new Float32Array(w);
    const per = mono.length / w;
    for (let i = 0; i < w; i++) {
      let m = 0;
      for (let j = Math.floor(i * per); j < Math.floor((i + 1) * per); j++) m = Math.max(m, Math.abs(mono[j]));
      this.peaks[i] = m;
    }
    this.draw();
  }

  setSegments(segs: Segment[]): void {
    this.segs = segs.map((s) => ({ ...s }));
    this.selected = -1;
    this.draw();
  }

  segments(): Segment[] {
    return this.segs.map((s) => ({ ...s }));
  }

  setPlayhead(t: number): void {
    this.playhead = t;
    this.draw();
  }

  private x2t(x: number): number {
    const w = this.canvas.width - LABEL_W;
    return Math.max(0, Math.min(this.duration, ((x - LABEL_W) / w) * this.duration));
  }

  private t2x(t: number): number {
    return LABEL_W + (this.duration > 0 ? (t / this.duration) * (this.canvas.width - LABEL_W) : 0);
  }

  private pos(e: PointerEvent): { x: number; y: number } {
    const r = this.canvas.getBoundingClientRect();
    return { x: ((e.clientX - r.left) * this.canvas.width) / r.width, y: ((e.clientY - r.top) * this.canvas.height) / r.height };
  }

  private down(e: PointerEvent): void {
    if (this.duration <= 0) return;
    const { x, y } = this.pos(e);
    this.canvas.focus();
    if (y < WAVE_H) {
      this.opts.onSeek(this.x2t(x));
      return;
    }
    const who = Math.min(PEOPLE - 1, Math.floor((y - WAVE_H) / LANE_H));
    const t = this.x2t(x);
    const hit = this.segs.findIndex((s) => s.who === who && s.start <= t && t <= s.end);
    if (hit >= 0) {
      this.selected = hit;
      this.draw();
      return;
    }
    this.selected = -1;
    this.drag = { who, t0: t, t1: t };
    this.canvas.setPointerCapture(e.pointerId);
  }

  private move(e: PointerEvent): void {
    if (!this.drag) return;
    this.drag.t1 = this.x2t(this.pos(e).x);
    this.draw();
  }

  private up(e: PointerEvent): void {
    if (!this.drag) return;
    this.drag.t1 = this.x2t(this.pos(e).x);
    const start = Math.min(this.drag.t0, this.drag.t1);
    const end = Math.max(this.drag.t0, this.drag.t1);
    const who = this.drag.who;
    this.drag = null;
    if (end - start >= 0.1) {
      this.segs.push({ start, end, who });
      this.segs.sort((a, b) => a.start - b.start);
      this.changed();
    } else this.draw();
  }

  private changed(): void {
    this.draw();
    this.opts.onChange(this.segments());
  }

  draw(): void {
    const g = this.canvas.getContext('2d');
    if (!g) return;
    const { width, height } = this.canvas;
    g.fillStyle = '#151a24';
    g.fillRect(0, 0, width, height);
    g.fillStyle = '#6b7a99';
    const mid = WAVE_H / 2;
    for (let i = 0; i < this.peaks.length; i++) {
      const h = Math.max(1, this.peaks[i] * (WAVE_H - 6));
      g.fillRect(LABEL_W + i, mid - h / 2, 1, h);
    }
    for (let p = 0; p < PEOPLE; p++) {
      const y = WAVE_H + p * LANE_H;
      g.fillStyle = p % 2 ? '#1b2130' : '#1f2636';
      g.fillRect(0, y, width, LANE_H);
      g.fillStyle = `#${this.opts.colors[p].toString(16).padStart(6, '0')}`;
      g.font = '12px system-ui, sans-serif';
      g.fillText(`P${p + 1}`, 4, y + LANE_H / 2 + 4);
      const lane = this.segs.map((s, i) => [s, i] as const).filter(([s]) => s.who === p);
      for (const [s, i] of lane) {
        g.globalAlpha = i === this.selected ? 1 : 0.75;
        g.fillRect(this.t2x(s.start), y + 4, Math.max(2, this.t2x(s.end) - this.t2x(s.start)), LANE_H - 8);
        if (i === this.selected) {
          g.strokeStyle = '#ffffff';
          g.strokeRect(this.t2x(s.start), y + 4, Math.max(2, this.t2x(s.end) - this.t2x(s.start)), LANE_H - 8);
        }
      }
      g.globalAlpha = 1;
      if (this.drag && this.drag.who === p) {
        g.globalAlpha = 0.5;
        const a = Math.min(this.drag.t0, this.drag.t1);
        const b = Math.max(this.drag.t0, this.drag.t1);
        g.fillRect(this.t2x(a), y + 4, this.t2x(b) - this.t2x(a), LANE_H - 8);
        g.globalAlpha = 1;
      }
    }
    g.fillStyle = '#ffffff';
    g.fillRect(this.t2x(this.playhead), 0, 1.5, height);
  }
}
