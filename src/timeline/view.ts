/**
 * The timeline canvas's layout and its mapping between canvas pixels and
 * seconds: which span of the recording is visible, which lane a pixel row is,
 * where a segment's edges are. No drawing, no events.
 */
import { PEOPLE } from '../contracts';
import type { Segment } from '../motion/marking';

/** Canvas layout in canvas pixels (the tests use it to aim the mouse). */
export const TIMELINE_LAYOUT = { waveHeight: 52, laneHeight: 30, labelWidth: 30, scrollHeight: 8 };
const { waveHeight: WAVE_H, laneHeight: LANE_H, labelWidth: LABEL_W } = TIMELINE_LAYOUT;

/** How close (canvas pixels) the pointer must be to a segment's edge to grab the edge. */
export const EDGE_PX = 6;

/** The visible span [scroll, scroll + span] of a recording of `duration` s, on a canvas `width` pixels wide. */
export interface TimelineView {
  duration: number;
  scroll: number;
  span: number;
  width: number;
}

/** Lane index under canvas row y: 0 … PEOPLE − 1, −1 for the waveform, −2 for the scrollbar. */
export const WAVEFORM = -1;
export const SCROLLBAR = -2;

/** Seconds at canvas column x (clamped to the recording). */
export function timeAt(v: TimelineView, x: number): number {
  const w = v.width - LABEL_W;
  return Math.max(0, Math.min(v.duration, v.scroll + ((x - LABEL_W) / w) * v.span));
}

/** Canvas column of time t. */
export function xAt(v: TimelineView, t: number): number {
  return LABEL_W + (v.span > 0 ? ((t - v.scroll) / v.span) * (v.width - LABEL_W) : 0);
}

export function laneAt(y: number): number {
  if (y < WAVE_H) return WAVEFORM;
  if (y >= WAVE_H + PEOPLE * LANE_H) return SCROLLBAR;
  return Math.floor((y - WAVE_H) / LANE_H);
}

/** Top row of lane p. */
export const laneTop = (p: number): number => WAVE_H + p * LANE_H;

/** Canvas pixel of a pointer event (the canvas may be scaled by CSS). */
export function canvasPoint(
  canvas: HTMLCanvasElement,
  e: { clientX: number; clientY: number },
): { x: number; y: number } {
  const r = canvas.getBoundingClientRect();
  return {
    x: ((e.clientX - r.left) * canvas.width) / r.width,
    y: ((e.clientY - r.top) * canvas.height) / r.height,
  };
}

/** Which edge of s column x grabs ('start' or 'end', the nearer), or null when neither is within EDGE_PX. */
export function edgeAt(v: TimelineView, s: Segment, x: number): 'start' | 'end' | null {
  const ds = Math.abs(xAt(v, s.start) - x);
  const de = Math.abs(xAt(v, s.end) - x);
  if (Math.min(ds, de) > EDGE_PX) return null;
  return ds <= de ? 'start' : 'end';
}

/** The view [scroll, scroll + span] for a zoom (seconds visible, 0 = all) and scroll, kept inside the recording. */
export function clampView(duration: number, zoom: number, scroll: number): { scroll: number; span: number } {
  let span = zoom > 0 ? Math.min(zoom, duration) : duration;
  span = Math.max(Math.min(duration, 1), span);
  return { span, scroll: Math.max(0, Math.min(duration - span, scroll)) };
}
