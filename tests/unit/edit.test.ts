import { describe, expect, it } from 'vitest';
import { SegmentEditor } from '../../src/timeline/edit';

const ed = () => {
  const e = new SegmentEditor(60);
  e.snapStep = 0;
  e.snapTolerance = 0;
  return e;
};

describe('SegmentEditor', () => {
  it("keeps segments sorted, clamped to the audio, and merges a speaker's touching segments", () => {
    const e = ed();
    e.add(1, 10, 12);
    e.add(0, 2, 4);
    e.add(1, 11.5, 14); // overlaps P2's own segment: merged
    e.add(2, 58, 70); // past the end: clamped
    e.add(0, 5, 5.01); // shorter than a frame: dropped
    expect(e.segments).toEqual([
      { who: 0, start: 2, end: 4 },
      { who: 1, start: 10, end: 14 },
      { who: 2, start: 58, end: 60 },
    ]);
  });

  it('undoes and redoes every edit; a drag is one step', () => {
    const e = ed();
    e.add(0, 1, 2);
    e.add(1, 3, 4);
    e.beginGesture();
    for (let k = 1; k <= 10; k++) e.update(1, { start: 3 + k * 0.1, end: 4 + k * 0.1 });
    e.endGesture();
    expect(e.segments[1]).toEqual({ who: 1, start: 4, end: 5 });
    e.undo();
    expect(e.segments[1]).toEqual({ who: 1, start: 3, end: 4 });
    e.undo();
    expect(e.segments).toHaveLength(1);
    e.redo();
    e.redo();
    expect(e.segments[1].start).toBeCloseTo(4, 9);
    e.remove(0);
    e.undo();
    expect(e.segments).toHaveLength(2);
    expect(e.canRedo).toBe(true);
    e.add(2, 10, 11); // a new edit clears the redo stack
    expect(e.canRedo).toBe(false);
  });

  it('moves keep the length and stay inside the recording; nudges resize edges', () => {
    const e = ed();
    e.add(0, 1, 3);
    e.update(0, { start: -5, end: -3 });
    expect(e.segments[0]).toEqual({ who: 0, start: 0, end: 2 });
    e.nudge(0, 0.5, 'end');
    e.nudge(0, 0.25, 'start');
    expect(e.segments[0]).toEqual({ who: 0, start: 0.25, end: 2.5 });
    e.nudge(0, -10, 'end'); // cannot invert: one frame remains
    expect(e.segments[0].end - e.segments[0].start).toBeCloseTo(1 / 30, 9);
  });

  it("snaps to other segments' edges first, then to the grid", () => {
    const e = new SegmentEditor(60);
    e.add(0, 1.0, 2.37);
    expect(e.snap(2.33)).toBeCloseTo(2.37, 9);
    expect(e.snap(5.04)).toBeCloseTo(5.0, 9);
    expect(e.snap(-3)).toBe(0);
    e.snapStep = 0;
    e.snapTolerance = 0;
    expect(e.snap(5.04)).toBe(5.04);
  });

  it('finds overlaps between speakers and resolves them: the later speaker takes the floor', () => {
    const e = ed();
    e.add(0, 0, 10);
    e.add(1, 4, 6); // inside P1's turn
    e.add(2, 9, 12); // over P1's end
    expect(e.overlaps()).toEqual([
      { start: 4, end: 6, who: [0, 1] },
      { start: 9, end: 10, who: [0, 2] },
    ]);
    expect(e.resolveOverlaps()).toBe(2);
    expect(e.overlaps()).toEqual([]);
    expect(e.segments).toEqual([
      { who: 0, start: 0, end: 4 },
      { who: 1, start: 4, end: 6 },
      { who: 0, start: 6, end: 9 },
      { who: 2, start: 9, end: 12 },
    ]);
    e.undo();
    expect(e.overlaps()).toHaveLength(2);
  });
});
