/**
 * Face and idle life (src/motion/life.ts) against its Python twin's vector (tests/vectors/life.json,
 * npm run vectors), and its behaviour: closed mouths in silence, on a DC offset and while listening; blinks at
 * human rates and lengths; toggles; the same seed the same life.
 */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { channelIndex, FPS, MOTION_DIM, PEOPLE } from '../../src/contracts';
import {
  ALL_ON,
  applyLife,
  computeLife,
  FACE_DIM,
  faceAt,
  type Life,
  life,
  lifeFromFeatures,
  lifeFromVoices,
  mixVoices,
  mulberry32,
  trackVoices,
} from '../../src/motion/life';
import { TOLERANCES } from './tolerances';

interface Case {
  seed: number;
  frames: number;
  levels: number[];
  tilts: number[];
  voiced: number[];
  marking: number[];
  gaze: number[];
  face: number[];
  breath: number[];
  saccade: number[];
}
const vec = JSON.parse(readFileSync('tests/vectors/life.json', 'utf8')) as Record<string, Case>;

/** A [frames × 132] motion whose gaze channels are the case's gaze [frames × 3 × 2]. */
function motionWithGaze(c: Case): Float32Array {
  const m = new Float32Array(c.frames * MOTION_DIM);
  for (let k = 0; k < c.frames; k++)
    for (let p = 0; p < PEOPLE; p++) {
      m[k * MOTION_DIM + p * 44 + channelIndex('gaze.yaw')] = c.gaze[(k * PEOPLE + p) * 2];
      m[k * MOTION_DIM + p * 44 + channelIndex('gaze.pitch')] = c.gaze[(k * PEOPLE + p) * 2 + 1];
    }
  return m;
}

const run = (c: Case): Life => computeLife({ ...c, motion: motionWithGaze(c) }, c.seed);

function maxDiff(a: ArrayLike<number>, b: ArrayLike<number>): number {
  expect(a.length).toBe(b.length);
  let m = 0;
  for (let i = 0; i < a.length; i++) m = Math.max(m, Math.abs(a[i] - b[i]));
  return m;
}

describe('the Python twin (tests/vectors/life.json)', () => {
  it('the shared generator draws the numbers the Python one does', () => {
    const r = mulberry32(1);
    expect([r(), r(), r()].map((x) => x.toFixed(12))).toEqual(['0.627073940588', '0.002735721180', '0.527447039960']);
  });
  for (const [name, c] of Object.entries(vec))
    it(`${name}: face, breath and saccades within ${TOLERANCES.life.absolute}`, () => {
      const l = run(c);
      expect(maxDiff(l.face, c.face)).toBeLessThanOrEqual(TOLERANCES.life.absolute);
      expect(maxDiff(l.breath, c.breath)).toBeLessThanOrEqual(TOLERANCES.life.absolute);
      expect(maxDiff(l.saccade, c.saccade)).toBeLessThanOrEqual(TOLERANCES.life.absolute);
    });
});

/** Blink starts (weight crossing 0.5 upwards) and the longest closure (frames above 0.5) of person p. */
function blinks(l: Life, p: number): { starts: number; longest: number } {
  let starts = 0;
  let run = 0;
  let longest = 0;
  for (let k = 0; k < l.frames; k++) {
    const w = l.face[(k * PEOPLE + p) * FACE_DIM + 6];
    if (w > 0.5) {
      if (run === 0) starts++;
      longest = Math.max(longest, ++run);
    } else run = 0;
  }
  return { starts, longest };
}

/** n frames of one level for everyone, all marked `speaking`, still gaze. */
function steady(n: number, level: number, speaking: boolean): Life {
  const z = new Float32Array(n * PEOPLE);
  return computeLife({
    frames: n,
    levels: new Float32Array(n * PEOPLE).fill(level),
    tilts: z,
    voiced: z,
    marking: new Float32Array(n * PEOPLE).fill(speaking ? 1 : 0),
    motion: new Float32Array(n * MOTION_DIM),
  });
}

describe('behaviour', () => {
  it('silence and a DC offset keep the mouth closed, even when marked speaking', () => {
    for (const level of [0, 12.98, 150]) {
      const l = steady(600, level, true);
      for (let i = 0; i < l.frames * PEOPLE; i++) expect(l.face[i * FACE_DIM]).toBe(0);
    }
  });

  it('a listener’s mouth stays closed however loud the mix', () => {
    const n = 300;
    const levels = new Float32Array(n * PEOPLE).map((_, i) => (Math.floor(i / 3 / 10) % 2 ? 160 : 5));
    const marking = new Float32Array(n * PEOPLE).map((_, i) => (i % 3 === 0 ? 1 : 0));
    const l = computeLife({
      frames: n,
      levels,
      tilts: levels,
      voiced: marking,
      marking,
      motion: new Float32Array(n * MOTION_DIM),
    });
    let speakerOpen = 0;
    for (let k = 0; k < n; k++) {
      speakerOpen += l.face[k * PEOPLE * FACE_DIM];
      for (const p of [1, 2]) expect(l.face[(k * PEOPLE + p) * FACE_DIM]).toBe(0);
    }
    expect(speakerOpen / n).toBeGreaterThan(0.3); // and the speaker's opens and closes with the syllables
  });

  it('the five vowels sum to the opening', () => {
    const c = vec.sample;
    const l = run(c);
    for (let i = 0; i < c.frames * PEOPLE; i++) {
      const f = l.face.subarray(i * FACE_DIM, i * FACE_DIM + 6);
      expect(f[1] + f[2] + f[3] + f[4] + f[5]).toBeCloseTo(f[0], 5);
    }
  });

  it('blinks at the cited human rates, none longer than 400 ms', () => {
    const minutes = 10;
    const n = minutes * 60 * FPS;
    const ranges = life.blink.humanRanges as unknown as { speaking: number[]; listening: number[]; maxBlinkMs: number };
    for (const speaking of [true, false]) {
      const l = steady(n, 0, speaking);
      for (let p = 0; p < PEOPLE; p++) {
        const b = blinks(l, p);
        const [lo, hi] = speaking ? ranges.speaking : ranges.listening;
        expect(b.starts / minutes).toBeGreaterThanOrEqual(lo);
        expect(b.starts / minutes).toBeLessThanOrEqual(hi);
        expect((b.longest / FPS) * 1000).toBeLessThan(ranges.maxBlinkMs);
      }
    }
  });

  it('breathing is slower while listening; toggles turn each part off', () => {
    const cycles = (l: Life) => {
      let c = 0;
      for (let k = 1; k < l.frames; k++) if (l.breath[k * PEOPLE] >= 0.5 && l.breath[(k - 1) * PEOPLE] < 0.5) c++;
      return c;
    };
    const n = 60 * FPS;
    const speaking = cycles(steady(n, 0, true));
    const listening = cycles(steady(n, 0, false));
    expect(Math.abs(speaking - life.breathing.perMinuteSpeaking)).toBeLessThanOrEqual(1);
    expect(Math.abs(listening - life.breathing.perMinuteListening)).toBeLessThanOrEqual(1);
    const l = run(vec.sample);
    const k = 40;
    const pose = new Float32Array(44);
    applyLife(pose, l, 0, k, { ...ALL_ON, breathing: false, blinks: false });
    expect(pose.every((v) => v === 0)).toBe(true);
    applyLife(pose, l, 0, k, ALL_ON);
    expect(pose[channelIndex('chest.x')]).toBeCloseTo(-1.2 * l.breath[k * PEOPLE], 6);
    expect(pose[channelIndex('gaze.yaw')]).toBeCloseTo(l.saccade[k * PEOPLE * 2], 6);
    const face = new Float32Array(FACE_DIM);
    let opened = 0;
    for (let f = 0; f < l.frames; f++) {
      faceAt(l, 1, f, { ...ALL_ON, mouths: false }, face);
      expect(face.subarray(0, 6).every((v) => v === 0)).toBe(true);
      opened += faceAt(l, 1, f, ALL_ON, face)[0];
    }
    expect(opened).toBeGreaterThan(0);
  });

  it('the same seed gives the same life; another seed other blinks', () => {
    const c = vec['own-levels'];
    expect(maxDiff(run(c).face, run(c).face)).toBe(0);
    expect(maxDiff(run(c).face, run({ ...c, seed: c.seed + 1 }).face)).toBeGreaterThan(0.5);
  });

  it('from a feature matrix: the mix’s mfcc0 drives whoever is marked', () => {
    const frames = 90;
    const feats = new Float32Array(frames * 33);
    for (let k = 0; k < frames; k++) {
      feats[k * 33] = k % 20 < 10 ? 120 : 0; // f0: voiced
      feats[k * 33 + 1] = k % 20 < 10 ? 150 : 2; // mfcc0: syllables
    }
    const marking = new Float32Array(frames * PEOPLE).map((_, i) => (i % 3 === 2 ? 1 : 0));
    const l = lifeFromFeatures(feats, marking, new Float32Array(frames * MOTION_DIM), frames);
    const open = (p: number) => Array.from({ length: frames }, (_, k) => l.face[(k * PEOPLE + p) * FACE_DIM]);
    expect(Math.max(...open(2))).toBeGreaterThan(0.8);
    expect(Math.max(...open(0), ...open(1))).toBe(0);
  });

  it('from per-person recordings: each mouth follows its own track, not the others’ speech', () => {
    const frames = 90;
    const talk = new Float32Array(frames * 33);
    for (let k = 0; k < frames; k++) {
      talk[k * 33] = k % 20 < 10 ? 120 : 0;
      talk[k * 33 + 1] = k % 20 < 10 ? 150 : 2;
    }
    const quiet = { data: new Float32Array(frames * 33).fill(1), frames };
    const everyone = new Float32Array(frames * PEOPLE).fill(1); // all three marked speaking (overlap)
    const motion = new Float32Array(frames * MOTION_DIM);
    const own = lifeFromVoices(trackVoices([{ data: talk, frames }, quiet], frames), everyone, motion, frames);
    const mix = lifeFromVoices(mixVoices(talk, frames), everyone, motion, frames);
    const open = (l: typeof own, p: number) =>
      Math.max(...Array.from({ length: frames }, (_, k) => l.face[(k * PEOPLE + p) * FACE_DIM]));
    expect(open(own, 0)).toBeGreaterThan(0.8);
    expect(open(own, 1)).toBe(0); // a silent track of its own
    expect(open(own, 2)).toBe(0); // no track at all
    expect(open(mix, 1)).toBeGreaterThan(0.8); // the mix would open every marked mouth
    expect(Array.from(own.face.filter((_, i) => Math.floor(i / FACE_DIM) % PEOPLE === 0))).toEqual(
      Array.from(mix.face.filter((_, i) => Math.floor(i / FACE_DIM) % PEOPLE === 0)),
    );
  });
});
