import { describe, expect, it } from 'vitest';
import { WindowCache } from '../../src/inference/window-cache';
import { rasterizeMarking } from '../../src/motion/marking';

describe('window cache: editing the marking regenerates only the windows it touches', () => {
  it('plans all windows first, then only the touched ones', () => {
    const frames = 30 * 60; // 60 s → windows every 90 frames
    const c = new WindowCache(frames, 90);
    const m1 = rasterizeMarking(
      [
        { start: 1, end: 10, who: 0 },
        { start: 20, end: 40, who: 1 },
      ],
      frames,
    );
    const p1 = c.plan(m1);
    expect(p1.missing).toEqual(p1.starts);
    for (const s of p1.starts) c.put(s, p1.keys.get(s)!, new Float32Array(120 * 132).fill(s));
    expect(c.plan(m1).missing).toEqual([]);
    // Move one segment boundary at 30 s (frame 900): only windows covering frame 900…929 change.
    const m2 = rasterizeMarking(
      [
        { start: 1, end: 10, who: 0 },
        { start: 20, end: 30, who: 1 },
        { start: 31, end: 40, who: 1 },
      ],
      frames,
    );
    const p2 = c.plan(m2);
    expect(p2.missing.length).toBeGreaterThan(0);
    expect(p2.missing.length).toBeLessThanOrEqual(3);
    for (const s of p2.missing) expect(s <= 929 && s + 120 > 900).toBe(true);
    const lead = c.leading(p2.starts, p2.keys);
    expect(lead.count).toBe(p2.starts.indexOf(p2.missing[0]));
    expect(lead.windows.length).toBe(lead.count);
    expect(lead.windows[0][0]).toBe(0);
  });
});
