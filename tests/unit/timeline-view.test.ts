/** The timeline's pure parts: pixel ↔ time mapping, lanes, edges, view clamping, waveform peaks, snap defaults. */
import { describe, expect, it } from 'vitest';
import { PEOPLE } from '../../src/contracts';
import { SegmentEditor } from '../../src/timeline/edit';
import { computePeaks, PEAK_BLOCK, peakIn } from '../../src/timeline/peaks';
import { SNAP_DEFAULTS } from '../../src/timeline/timeline';
import {
  clampView,
  edgeAt,
  TIMELINE_LAYOUT as L,
  laneAt,
  SCROLLBAR,
  timeAt,
  WAVEFORM,
  xAt,
} from '../../src/timeline/view';

const view = { duration: 20, scroll: 5, span: 10, width: 1030 };

describe('timeline view', () => {
  it('maps time to pixels and back inside the visible span, clamped to the recording', () => {
    expect(xAt(view, 5)).toBe(L.labelWidth);
    expect(xAt(view, 15)).toBe(view.width);
    for (const t of [5, 7.25, 14.9]) expect(timeAt(view, xAt(view, t))).toBeCloseTo(t, 12);
    expect(timeAt({ ...view, scroll: 0 }, 0)).toBe(0);
    expect(timeAt({ ...view, scroll: 15 }, 5000)).toBe(20);
  });
  it('rows: waveform, one lane per person, scrollbar', () => {
    expect(laneAt(0)).toBe(WAVEFORM);
    for (let p = 0; p < PEOPLE; p++) expect(laneAt(L.waveHeight + p * L.laneHeight + 1)).toBe(p);
    expect(laneAt(L.waveHeight + PEOPLE * L.laneHeight)).toBe(SCROLLBAR);
  });
  it('grabs the nearer edge within a few pixels', () => {
    const s = { start: 6, end: 8, who: 0 };
    expect(edgeAt(view, s, xAt(view, 6) + 3)).toBe('start');
    expect(edgeAt(view, s, xAt(view, 8) - 3)).toBe('end');
    expect(edgeAt(view, s, xAt(view, 7))).toBeNull();
  });
  it('keeps the view inside the recording, at least 1 s wide', () => {
    expect(clampView(20, 0, 3)).toEqual({ span: 20, scroll: 0 });
    expect(clampView(20, 5, 18)).toEqual({ span: 5, scroll: 15 });
    expect(clampView(20, 0.2, -1)).toEqual({ span: 1, scroll: 0 });
  });
});

describe('waveform peaks', () => {
  it('max |x| per block, and over any time range', () => {
    const x = new Float32Array(PEAK_BLOCK * 4);
    x[10] = -0.5;
    x[PEAK_BLOCK * 2 + 3] = 0.25;
    const p = computePeaks(x, 16000);
    expect(Array.from(p.blocks)).toEqual([0.5, 0, 0.25, 0]);
    expect(p.rate).toBe(16000 / PEAK_BLOCK);
    expect(peakIn(p, 0, (4 * PEAK_BLOCK) / 16000)).toBe(0.5);
    expect(peakIn(p, PEAK_BLOCK / 16000, (2 * PEAK_BLOCK) / 16000)).toBe(0);
    expect(peakIn(p, (2 * PEAK_BLOCK) / 16000, (2 * PEAK_BLOCK) / 16000)).toBe(0.25); // at least one block
  });
});

describe('snap defaults', () => {
  it('are the editor’s, and setSnapping switches between them and off', () => {
    const ed = new SegmentEditor(10);
    expect([ed.snapStep, ed.snapTolerance]).toEqual([SNAP_DEFAULTS.stepS, SNAP_DEFAULTS.toleranceS]);
    ed.setSnapping(false);
    expect([ed.snapping, ed.snapStep, ed.snapTolerance]).toEqual([false, 0, 0]);
    ed.setSnapping(true);
    expect([ed.snapping, ed.snapStep, ed.snapTolerance]).toEqual([true, 0.1, 0.08]);
  });
});
