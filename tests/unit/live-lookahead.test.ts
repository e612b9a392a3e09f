/** LiveEngine with a causal generator that sees `lookahead` frames ahead: what it shows, and when. */
import { describe, expect, it } from 'vitest';
import { MOTION_DIM, PEOPLE, WINDOW } from '../../src/contracts';
import { LiveEngine, type LiveFrames } from '../../src/live/engine';

/** A 180 Hz tone at half scale: audio for the face and features (one mixed stream; the marking is held keys). */
const voice = Float32Array.from({ length: 16000 * 5 }, (_, i) => 0.5 * Math.sin((2 * Math.PI * 180 * i) / 16000));

describe('LiveEngine with a causal generator', () => {
  it.each([0, 3])(
    'shows frame k once k + %i frames are heard, from the window row that many before its newest',
    async (ahead) => {
      const sr = 16000;
      // one mixed stream, participant 1's key held 2–3.5 s: a marking that is never revised, so every pose shown
      // is exactly its window's row (no seam offsets)
      const generate = async (_s: Float32Array, marking: Float32Array) => {
        const out = new Float32Array(WINDOW * MOTION_DIM);
        for (let r = 0; r < WINDOW; r++) out[r * MOTION_DIM + 44] = marking[r * PEOPLE + 1];
        return out;
      };
      const got: LiveFrames[] = [];
      let heard = 0; // frames whose audio has been heard (the faces follow the audio at once)
      const lead: number[] = [];
      const e = new LiveEngine(
        { vad: async () => 0, generate },
        {
          streams: 1,
          tick: 2,
          lookahead: ahead,
          motionMin: new Float32Array(MOTION_DIM),
          motionMax: new Float32Array(MOTION_DIM).fill(1),
        },
        (f) => {
          got.push(f);
          lead.push(heard - (f.first + f.count));
        },
        (x) => {
          throw x;
        },
        (f) => {
          heard = f.first + f.count;
        },
      );
      for (let i = 0; i < voice.length; i += 160) {
        if (i === 2 * sr) e.setHeld(1, true);
        if (i === 3.5 * sr) e.setHeld(1, false);
        e.push([voice.subarray(i, i + 160)]);
        await e.drain();
        await new Promise((r) => setTimeout(r, 0));
      }
      let next = 0;
      for (const f of got) {
        expect(f.first).toBe(next);
        next += f.count;
        // each frame's pose is the window's row for that very frame: it matches the marking it was told
        for (let j = 0; j < f.count; j++) expect(f.motion[j * MOTION_DIM + 44]).toBe(f.marking[j * PEOPLE + 1]);
      }
      expect(Math.min(...lead)).toBeGreaterThanOrEqual(ahead); // never shown before its lookahead is heard
      expect(next).toBeGreaterThan(150 - 6 - ahead);
      const told = (k: number) => {
        const f = got.find((g) => k >= g.first && k < g.first + g.count)!;
        return f.marking[(k - f.first) * PEOPLE + 1];
      };
      const first = Array.from({ length: next }, (_, k) => told(k)).indexOf(1);
      expect(Math.abs(first - 60)).toBeLessThanOrEqual(1);
      expect([told(55), told(64), told(100), told(110)]).toEqual([0, 1, 1, 0]);
    },
  );
});
