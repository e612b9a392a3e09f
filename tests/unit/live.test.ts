/**
 * Live mode's pure parts: the causal VAD marking (twin of speechSegments +
 * rasterizeMarking), the seam join, and the engine with stand-in VAD and generator.
 */
import { describe, expect, it } from 'vitest';
import { jointOffset, MOTION_DIM, PEOPLE, SPEECH_DIM, WINDOW } from '../../src/contracts';
import { StreamingExtractor } from '../../src/features/extract';
import { LiveEngine, type LiveFrames, TURN_FAST_FRAMES } from '../../src/live/engine';
import { type LiveFace, LiveFaces } from '../../src/live/faces';
import { LiveJoiner, liveTaus } from '../../src/live/join';
import { CONFIRM_SECONDS, LiveMarker, ONSET_MIN_P } from '../../src/live/marker';
import { FACE_DIM } from '../../src/motion/life';
import { rasterizeMarking } from '../../src/motion/marking';
import { speechSegments } from '../../src/vad/segments';

const tone = (rate: number, hz: number, seconds: number) =>
  Float32Array.from({ length: Math.round(rate * seconds) }, (_, i) => 0.5 * Math.sin((2 * Math.PI * hz * i) / rate));

describe('LiveMarker', () => {
  const F = 512 / 16000;
  const probs = (seconds: number, speech: [number, number][]) => {
    const p = new Float32Array(Math.ceil(seconds / F)).fill(0.05);
    for (const [a, b] of speech) for (let i = Math.floor(a / F); i < Math.ceil(b / F); i++) p[i] = 0.9;
    return p;
  };

  it('ends up with the offline marking (speechSegments → rasterizeMarking) of the same probabilities', () => {
    const p = probs(12, [
      [1, 3],
      [3.4, 4], // a pause shorter than minSilence: one turn
      [6, 8.5],
    ]);
    const m = new LiveMarker();
    for (const v of p) m.push(v);
    const offline = rasterizeMarking(speechSegments(p, 0, 12), m.frames);
    let diff = 0;
    for (let k = 0; k < m.frames; k++) diff += Math.abs(m.at(k) - offline[k * PEOPLE]);
    expect(diff).toBe(0);
  });

  it('marks a turn from its onset as soon as the onset frame is seen, back to the onset less the pad', () => {
    const m = new LiveMarker();
    const p = probs(3, [[1, 2]]);
    let k = 0;
    for (; k < p.length && !m.isSpeaking; k++) m.push(p[k]);
    expect(k * F - 1).toBeLessThan(F + 1e-9); // detected within one VAD frame
    expect(m.at(m.frames - 1)).toBe(1); // the newest frame known is the speaker's already
    expect(m.at(27)).toBe(0);
  });
});

describe('LiveMarker with loudness', () => {
  it('starts a turn at p ≥ off when the frame is loud, not when it is quiet', () => {
    const quiet = new LiveMarker();
    quiet.push(0.4, 0.001);
    expect(quiet.isSpeaking).toBe(false);
    const loud = new LiveMarker();
    loud.push(0.4, 0.05);
    expect(loud.isSpeaking).toBe(true);
    const noise = new LiveMarker();
    noise.push(0.1, 0.3); // loud but not speech-like: no turn
    expect(noise.isSpeaking).toBe(false);
  });
});

describe('LiveMarker onsets on the energy, confirmed or retracted by the VAD', () => {
  const F = 512 / 16000;
  const run = (frames: number, at: (t: number) => [number, number]) => {
    const m = new LiveMarker();
    const changes: [number, number][] = [];
    let firstMarked = -1;
    for (let i = 0; i < frames; i++) {
      const [p, rms] = at(i * F);
      const c = m.push(p, rms);
      if (c >= 0) changes.push([i * F, c]);
      if (firstMarked < 0 && m.isSpeaking) firstMarked = i * F;
    }
    return { m, changes, firstMarked };
  };

  it('a soft onset is marked from the energy rise, before the VAD is sure, and stays a turn', () => {
    // room noise at −66 dBFS; speech from 1 s at −40 dBFS whose probability crosses `on` only 0.35 s later
    const { m, firstMarked } = run(Math.ceil(3 / F), (t) => [
      t < 1 ? 0.05 : t < 1.35 ? ONSET_MIN_P : t < 2.5 ? 0.9 : 0.05,
      t >= 1 && t < 2.5 ? 0.01 : 0.0005,
    ]);
    expect(firstMarked).toBeGreaterThanOrEqual(1 - F);
    expect(firstMarked).toBeLessThan(1 + F + 1e-9); // within one VAD frame of the rise, not 0.35 s later
    expect(m.at(31)).toBe(1); // frame 31 (1.03 s) is the speaker's
    expect(m.at(60)).toBe(1);
    expect(m.retracted).toBe(0);
  });

  it('a cough the VAD never confirms is retracted: marked for at most CONFIRM_SECONDS, then listening again', () => {
    const { m, changes } = run(Math.ceil(3 / F), (t) => [ONSET_MIN_P, t >= 1 && t < 1.2 ? 0.08 : 0.0005]);
    expect(m.retracted).toBe(1);
    expect(changes.length).toBe(2); // the onset, and its retraction back to the same frame
    expect(changes[1][1]).toBe(changes[0][1]);
    expect(changes[1][0] - changes[0][0]).toBeLessThanOrEqual(CONFIRM_SECONDS + F);
    for (let k = 0; k < m.frames; k++) expect(m.at(k)).toBe(0);
  });

  it('steady noise (a keyboard for 5 s) is retracted once, not re-triggered every CONFIRM_SECONDS', () => {
    const { m } = run(Math.ceil(7 / F), (t) => [
      ONSET_MIN_P + 0.05,
      t >= 1 && t < 6 ? 0.01 * (1 + ((t * 37) % 1)) : 0.0005,
    ]);
    expect(m.retracted).toBe(1);
    expect(m.isSpeaking).toBe(false);
  });

  it('a first frame has no floor: a loud start with a low probability is not an onset', () => {
    const m = new LiveMarker();
    m.push(0.1, 0.3);
    expect(m.isSpeaking).toBe(false);
  });
});

describe('LiveMarker: a new speaker takes the floor', () => {
  const F = 512 / 16000;
  it("ends a silent speaker's turn where their silence began, at once, not minSilence later", () => {
    const a = new LiveMarker();
    for (let t = 0; t < 3.2; t += F) a.push(t >= 1 && t < 3 ? 0.9 : 0.05); // spoke 1–3 s, silent 0.2 s
    expect(a.isSpeaking).toBe(true); // minSilence (0.7 s) has not passed
    const changed = a.yieldFloor();
    expect(a.isSpeaking).toBe(false);
    expect(Math.abs(changed / 30 - 3.03)).toBeLessThan(0.05); // the silence's start plus the pad
    for (let k = changed; k < a.frames; k++) expect(a.at(k)).toBe(0);
    expect(a.at(changed - 1)).toBe(1);
  });

  it('leaves a speaker who is still sounding, barely paused, or not speaking, as they are', () => {
    const sounding = new LiveMarker();
    for (let t = 0; t < 2; t += F) sounding.push(t >= 1 ? 0.9 : 0.05);
    expect(sounding.yieldFloor()).toBe(-1);
    expect(sounding.isSpeaking).toBe(true);
    const breath = new LiveMarker(); // silent for 0.1 s, under YIELD_SILENCE_SECONDS
    for (let t = 0; t < 3.1; t += F) breath.push(t >= 1 && t < 3 ? 0.9 : 0.05);
    expect(breath.yieldFloor()).toBe(-1);
    const murmur = new LiveMarker(); // silent 0.3 s, but the newest frame is back over `off`
    for (let t = 0; t < 3.3; t += F) murmur.push(t >= 1 && t < 3 ? 0.9 : t >= 3.26 ? 0.4 : 0.05);
    expect(murmur.yieldFloor()).toBe(-1);
    expect(murmur.isSpeaking).toBe(true);
    expect(new LiveMarker().yieldFloor()).toBe(-1);
  });
});

describe('LiveJoiner', () => {
  it('is continuous at each seam and converges on the new window', () => {
    const C = 2;
    const W = 20;
    const j = new LiveJoiner(C, 4);
    const win = (v: number) => new Float32Array(W * C).fill(v);
    const a = j.append(win(0), 3);
    expect(Array.from(a)).toEqual([0, 0, 0, 0, 0, 0]);
    const b = j.append(win(1), 10); // every frame of the new window says 1: a jump of 1 at the seam
    expect(b[0]).toBeLessThan(0.25); // the first new frame stays near the shown 0
    for (let i = 1; i < 10; i++) expect(b[i * C]).toBeGreaterThan(b[(i - 1) * C]);
    expect(b[9 * C]).toBeGreaterThan(0.9);
  });
});

describe('LiveJoiner with a time constant per channel', () => {
  it('a fast channel (gaze) takes the new window within a few frames, a slow one (an arm) eases in', () => {
    const j = new LiveJoiner(2, [1, 6]);
    const W = 20;
    j.append(new Float32Array(W * 2), 2);
    const b = j.append(new Float32Array(W * 2).fill(1), 4);
    expect(b[3 * 2]).toBeGreaterThan(0.98); // fast: e^(−4) left of the jump after 4 frames
    expect(b[3 * 2 + 1]).toBeLessThan(0.5); // slow: e^(−4/6) ≈ 0.51 of it still there
  });

  it("liveTaus: 1 for every person's gaze, head and neck, 6 for the rest", () => {
    const t = liveTaus();
    expect(t.length).toBe(MOTION_DIM);
    for (let p = 0; p < PEOPLE; p++) {
      expect(t[p * 44 + jointOffset('gaze')]).toBe(1);
      expect(t[p * 44 + jointOffset('neck') + 2]).toBe(1);
      expect(t[p * 44 + jointOffset('spine')]).toBe(6);
      expect(t[p * 44 + jointOffset('leftUpperArm')]).toBe(6);
    }
    expect(() => new LiveJoiner(3, [1, 2])).toThrow(/2 time constants for 3 channels/);
  });
});

describe('LiveEngine (stand-in VAD and generator)', () => {
  it('marks the participant who speaks and sends every frame once, in order, from the generator', async () => {
    const sr = 16000;
    const seconds = 6;
    const voice = tone(sr, 180, seconds);
    // participant 1 speaks from 2 s to 4 s; the stand-in VAD says speech where the frame has energy
    const tracks = [0, 1, 2].map((p) => voice.map((v, i) => (p === 1 && i >= 2 * sr && i < 4 * sr ? v : 0)));
    const vad = async (_who: number, f: Float32Array) => (f.reduce((s, v) => s + v * v, 0) > 1 ? 0.9 : 0.05);
    // the stand-in generator: participant p's channel 0 = their marking at each row (in [0, 1])
    const generate = async (_speech: Float32Array, marking: Float32Array) => {
      expect(_speech.length).toBe(WINDOW * SPEECH_DIM);
      const out = new Float32Array(WINDOW * MOTION_DIM);
      for (let r = 0; r < WINDOW; r++)
        for (let p = 0; p < PEOPLE; p++) out[r * MOTION_DIM + p * 44] = marking[r * PEOPLE + p];
      return out;
    };
    const got: LiveFrames[] = [];
    const errors: Error[] = [];
    const min = new Float32Array(MOTION_DIM);
    const max = new Float32Array(MOTION_DIM).fill(1);
    const faces: LiveFace[] = [];
    const e = new LiveEngine(
      { vad, generate },
      { streams: 3, tick: 3, motionMin: min, motionMax: max },
      (f) => got.push(f),
      (x) => errors.push(x),
      (f) => faces.push(f),
    );
    const chunk = 160; // 10 ms, as an AudioWorklet delivers
    for (let i = 0; i < voice.length; i += chunk) {
      e.push(tracks.map((t) => t.subarray(i, i + chunk)));
      await e.drain();
      await new Promise((r) => setTimeout(r, 0));
    }
    expect(errors).toEqual([]);
    let next = 0;
    for (const f of got) {
      expect(f.first).toBe(next);
      next += f.count;
    }
    expect(next).toBeGreaterThan(seconds * 30 - 12); // within the window lookahead and a tick of the end
    const speaking = (k: number) => {
      const f = got.find((g) => k >= g.first && k < g.first + g.count)!;
      return f.marking[(k - f.first) * PEOPLE + 1];
    };
    expect(speaking(55)).toBe(0);
    expect(speaking(62)).toBe(1);
    expect(speaking(115)).toBe(1);
    expect(speaking(160)).toBe(0);
    expect(e.dropped).toBe(0);
    const onsets = got.flatMap((g) => g.onsets);
    expect(onsets).toHaveLength(1); // participant 1's stream turned audible once, at 2 s
    expect(onsets[0].who).toBe(1);
    expect(Math.abs(onsets[0].frame - 60)).toBeLessThan(1);
    // faces, frame by frame as the audio is heard: participant 1's mouth opens within 3 frames of the onset (its own
    // stream, before any marking), the others' never
    let k = 0;
    const open: number[][] = [[], [], []];
    for (const f of faces) {
      expect(f.first).toBe(k);
      k += f.count;
      for (let j = 0; j < f.count; j++) for (let p = 0; p < 3; p++) open[p].push(f.face[(j * 3 + p) * FACE_DIM]);
    }
    expect(k).toBeGreaterThan(seconds * 30 - 3);
    const firstOpen = open[1].findIndex((v) => v > 0.3);
    expect(firstOpen).toBeGreaterThanOrEqual(59);
    expect(firstOpen).toBeLessThanOrEqual(63);
    expect(Math.max(...open[0], ...open[2])).toBe(0);
    expect(Math.max(...open[1].slice(130))).toBeLessThan(0.05); // closed again after 4 s
  });
});

/** Feeds an engine its participants' tracks in 10 ms chunks, as an AudioWorklet delivers, letting each settle. */
async function play(e: LiveEngine, tracks: Float32Array[]): Promise<void> {
  for (let i = 0; i < tracks[0].length; i += 160) {
    e.push(tracks.map((t) => t.subarray(i, i + 160)));
    await e.drain();
    await new Promise((r) => setTimeout(r, 0));
  }
}

describe('LiveEngine tick', () => {
  it('generates every frame for TURN_FAST_FRAMES after a change of speaker, every `tick` frames otherwise', async () => {
    const sr = 16000;
    const voice = tone(sr, 180, 5);
    // participant 1 speaks from 2 s on
    const tracks = [0, 1, 2].map((p) => voice.map((v, i) => (p === 1 && i >= 2 * sr ? v : 0)));
    const vad = async (_who: number, f: Float32Array) => (f.reduce((s, v) => s + v * v, 0) > 1 ? 0.9 : 0.05);
    const ends: number[] = []; // the newest frame of each window generated
    const e = new LiveEngine(
      {
        vad,
        generate: async (_s, _m, first) => {
          ends.push(first + WINDOW);
          return new Float32Array(WINDOW * MOTION_DIM);
        },
      },
      { streams: 3, tick: 2, motionMin: new Float32Array(MOTION_DIM), motionMax: new Float32Array(MOTION_DIM) },
      () => {},
      (x) => {
        throw x;
      },
    );
    await play(e, tracks);
    const steps = (a: number, b: number) =>
      ends.filter((n, j) => j > 0 && n > a && n <= b).map((n) => n - ends[ends.indexOf(n) - 1]);
    expect(steps(20, 55).every((d) => d === 2)).toBe(true); // nobody speaks: every tick
    const onset = ends.find((n) => n > 60)!;
    expect(onset).toBeLessThan(66); // the turn is marked from its first frames
    const fast = steps(onset + 2, onset + TURN_FAST_FRAMES - 2);
    expect(fast.length).toBeGreaterThan(15);
    expect(fast.every((d) => d === 1)).toBe(true); // the turn's first frames: every frame
    expect(steps(onset + TURN_FAST_FRAMES + 4, 140).every((d) => d === 2)).toBe(true); // back to every tick
  });
});

describe('LiveEngine turn-taking', () => {
  const sr = 16000;
  /**
   * Each participant's track is a tone where `sounds(p, i)`, silence elsewhere; the stand-in VAD gives `loud(p)` to
   * a frame with energy, 0.05 otherwise. Returns the marking the generator was told for frame k, participant p.
   */
  async function toldMarking(seconds: number, sounds: (p: number, i: number) => boolean, loud: (p: number) => number) {
    const voice = tone(sr, 180, seconds);
    const tracks = [0, 1, 2].map((p) => voice.map((v, i) => (sounds(p, i) ? v : 0)));
    const vad = async (who: number, f: Float32Array) => (f.reduce((s, v) => s + v * v, 0) > 1 ? loud(who) : 0.05);
    const got: LiveFrames[] = [];
    const e = new LiveEngine(
      { vad, generate: async () => new Float32Array(WINDOW * MOTION_DIM) },
      { streams: 3, tick: 2, motionMin: new Float32Array(MOTION_DIM), motionMax: new Float32Array(MOTION_DIM) },
      (f) => got.push(f),
      (x) => {
        throw x;
      },
    );
    await play(e, tracks);
    return (k: number, p: number) => {
      const f = got.find((g) => k >= g.first && k < g.first + g.count)!;
      return f.marking[(k - f.first) * PEOPLE + p];
    };
  }

  it("a new speaker ends the previous one's turn at once when they have fallen silent (no overlap is generated)", async () => {
    // participant 0 speaks 0.5–2 s, participant 2 from 2.2 s (a 0.2 s gap, under minSilence)
    const told = await toldMarking(
      5,
      (p, i) => (p === 0 && i >= 0.5 * sr && i < 2 * sr) || (p === 2 && i >= 2.2 * sr),
      () => 0.9,
    );
    for (let k = 68; k < 120; k++) expect([told(k, 0), told(k, 2)]).toEqual([0, 1]); // from 2.27 s
  });

  it("a sound the VAD has not confirmed (an energy onset) does not end the speaker's turn", async () => {
    // participant 0 speaks 0.5–2 s and from 2.5 s; in the pause participant 2 coughs (loud, p 0.25: tentative)
    const told = await toldMarking(
      4,
      (p, i) =>
        (p === 0 && ((i >= 0.5 * sr && i < 2 * sr) || i >= 2.5 * sr)) || (p === 2 && i >= 2.2 * sr && i < 2.3 * sr),
      (who) => (who === 2 ? 0.25 : 0.9),
    );
    for (let k = 60; k < 110; k++) expect(told(k, 0)).toBe(1); // 0's turn runs on through the pause
  });
});

describe('LiveFaces', () => {
  it('one mixed stream: the mix drives only whoever holds their key', () => {
    const sr = 16000;
    const voice = tone(sr, 180, 3).map((v, i) => (Math.floor(i / 2000) % 2 ? v : v * 0.01)); // syllable-like bursts
    const faces = new LiveFaces(1);
    const x = new StreamingExtractor();
    const held: number[][] = [[], [], []];
    const open: number[][] = [[], [], []];
    for (let i = 0; i < voice.length; i += 320) {
      const chunk = voice.subarray(i, i + 320);
      const mix = x.push(chunk);
      for (let k = 0; k < mix.frames; k++) for (let p = 0; p < 3; p++) held[p].push(p === 2 ? 1 : 0);
      const f = faces.push([chunk], mix, held);
      for (let j = 0; j < f.count; j++) for (let p = 0; p < 3; p++) open[p].push(f.face[(j * 3 + p) * FACE_DIM]);
    }
    expect(Math.max(...open[2])).toBeGreaterThan(0.5);
    expect(Math.max(...open[0], ...open[1])).toBe(0);
  });
});
