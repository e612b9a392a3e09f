/**
 * Drawing the timeline: the waveform with second ticks, the loop range, one
 * lane per interlocutor with its segments (the selected one outlined), the
 * segments being made, overlaps hatched red, the scrollbar and the playhead.
 * A pure function of what it is given (a `TimelineScene`).
 */
import { PEOPLE } from '../contracts';
import type { Segment } from '../motion/marking';
import type { Overlap } from './edit';
import { type Peaks, peakIn } from './peaks';
import { laneTop, TIMELINE_LAYOUT, type TimelineView, xAt } from './view';

const { waveHeight: WAVE_H, laneHeight: LANE_H, labelWidth: LABEL_W, scrollHeight: SCROLL_H } = TIMELINE_LAYOUT;
const hex = (c: number) => `#${c.toString(16).padStart(6, '0')}`;

export interface TimelineScene {
  view: TimelineView;
  peaks: Peaks;
  segments: Segment[];
  selected: number;
  overlaps: Overlap[];
  loop: [number, number] | null;
  playhead: number;
  colors: number[];
  /** Segments being made (a drag on a lane, a key held while playing): who, from, to. */
  pending: { who: number; t0: number; t1: number }[];
}

/** Seconds between ticks: the first step at least 60 px apart. */
const tickStep = (span: number, w: number) =>
  [0.5, 1, 2, 5, 10, 30, 60, 120, 300, 600].find((s) => (s / span) * w >= 60) ?? 600;

function tickLabel(s: number, step: number): string {
  const m = Math.floor(s / 60);
  const digits = step < 1 ? 1 : 0;
  return m ? `${m}:${(s % 60).toFixed(digits).padStart(2, '0')}` : `${s.toFixed(digits)}s`;
}

function drawWaveform(g: CanvasRenderingContext2D, v: TimelineView, peaks: Peaks): void {
  const w = v.width - LABEL_W;
  g.fillStyle = '#6b7a99';
  const mid = WAVE_H / 2;
  if (!(v.span > 0 && peaks.blocks.length)) return;
  // the max of the blocks under each pixel
  for (let i = 0; i < w; i++) {
    const m = peakIn(peaks, v.scroll + (i / w) * v.span, v.scroll + ((i + 1) / w) * v.span);
    const h = Math.max(1, m * (WAVE_H - 8));
    g.fillRect(LABEL_W + i, mid - h / 2, 1, h);
  }
  const step = tickStep(v.span, w);
  g.fillStyle = '#8792a8';
  g.font = '10px system-ui, sans-serif';
  for (let s = Math.ceil(v.scroll / step) * step; s <= v.scroll + v.span; s += step) {
    const x = xAt(v, s);
    g.fillRect(x, 0, 1, 4);
    g.fillText(tickLabel(s, step), x + 2, 11);
  }
}

function drawLanes(g: CanvasRenderingContext2D, sc: TimelineScene): void {
  const v = sc.view;
  for (let p = 0; p < PEOPLE; p++) {
    const y = laneTop(p);
    const color = hex(sc.colors[p]);
    g.fillStyle = p % 2 ? '#1b2130' : '#1f2636';
    g.fillRect(0, y, v.width, LANE_H);
    g.fillStyle = color;
    g.font = '12px system-ui, sans-serif';
    g.fillText(`P${p + 1}`, 5, y + LANE_H / 2 + 4);
    sc.segments.forEach((s, i) => {
      if (s.who !== p) return;
      const x0 = xAt(v, s.start);
      const x1 = xAt(v, s.end);
      if (x1 < LABEL_W || x0 > v.width) return;
      g.globalAlpha = i === sc.selected ? 1 : 0.72;
      g.fillStyle = color;
      g.fillRect(Math.max(LABEL_W, x0), y + 4, Math.max(2, x1 - Math.max(LABEL_W, x0)), LANE_H - 8);
      g.globalAlpha = 1;
      if (i === sc.selected) {
        g.strokeStyle = '#ffffff';
        g.lineWidth = 2;
        g.strokeRect(x0, y + 4, Math.max(2, x1 - x0), LANE_H - 8);
      }
    });
    for (const { who, t0, t1 } of sc.pending) {
      if (who !== p) continue;
      g.globalAlpha = 0.45;
      g.fillStyle = color;
      g.fillRect(xAt(v, Math.min(t0, t1)), y + 4, Math.abs(xAt(v, t1) - xAt(v, t0)), LANE_H - 8);
      g.globalAlpha = 1;
    }
  }
}

/** Overlaps: red hatching over both lanes. */
function drawOverlaps(g: CanvasRenderingContext2D, v: TimelineView, overlaps: Overlap[]): void {
  g.strokeStyle = 'rgba(255,80,80,0.9)';
  g.lineWidth = 1;
  for (const o of overlaps) {
    const x0 = xAt(v, o.start);
    const x1 = xAt(v, o.end);
    for (const who of o.who) {
      const y = laneTop(who) + 4;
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
}

export function drawTimeline(canvas: HTMLCanvasElement, sc: TimelineScene): void {
  const g = canvas.getContext('2d');
  if (!g) return;
  const v = sc.view;
  const { height } = canvas;
  const w = v.width - LABEL_W;
  g.fillStyle = '#151a24';
  g.fillRect(0, 0, v.width, height);
  drawWaveform(g, v, sc.peaks);
  if (sc.loop) {
    g.fillStyle = 'rgba(120,170,255,0.18)';
    g.fillRect(xAt(v, sc.loop[0]), 0, xAt(v, sc.loop[1]) - xAt(v, sc.loop[0]), height - SCROLL_H);
  }
  drawLanes(g, sc);
  drawOverlaps(g, v, sc.overlaps);
  // scrollbar
  const sy = height - SCROLL_H;
  g.fillStyle = '#10141c';
  g.fillRect(LABEL_W, sy, w, SCROLL_H);
  if (v.duration > 0) {
    g.fillStyle = '#4a5670';
    g.fillRect(LABEL_W + (v.scroll / v.duration) * w, sy + 1, Math.max(6, (v.span / v.duration) * w), SCROLL_H - 2);
  }
  g.fillStyle = '#ffffff';
  const px = xAt(v, sc.playhead);
  if (px >= LABEL_W && px <= v.width) g.fillRect(px, 0, 1.5, height - SCROLL_H);
}
