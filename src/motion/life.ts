/**
 * Face and idle life (contracts/life.json): mouths from the speech, blinks, breathing, gaze micro-saccades, added
 * after the generator's output and never fed back into it. Causal and frame by frame (`PersonLife.step`), so live
 * mode runs the same steps as a whole recording (`lifeFromFeatures`). Python twin: export/s2m/shared/life.py, both pinned
 * by tests/vectors/life.json.
 */
import lifeJson from '../../contracts/life.json';
import { channelIndex, FPS, featureConfig, MOTION_DIM, PEOPLE } from '../contracts';
import type { Life, MotionClip } from './clip';

export const life = lifeJson as unknown as {
  faceChannels: string[];
  mouth: Record<string, number> & { levelFeature: string; tiltFeature: string };
  blink: Record<string, number> & { shape: number[]; humanRanges: Record<string, number[] | number> };
  breathing: { perMinuteSpeaking: number; perMinuteListening: number; inhaleShare: number };
  saccades: { holdFrames: [number, number]; yawDeg: number; pitchDeg: number };
  seedStreams: Record<'blink' | 'breathing' | 'saccades', number>;
};
const breathingAmplitudes = (lifeJson.breathing as { amplitudeDeg: Record<string, number> }).amplitudeDeg;

export const FACE_DIM = life.faceChannels.length;

/** What a viewer can turn off: mouths, blinks (with the gaze micro-saccades), breathing. */
export interface LifeToggles {
  mouths: boolean;
  blinks: boolean;
  breathing: boolean;
}
export const ALL_ON: LifeToggles = { mouths: true, blinks: true, breathing: true };

export type { Life } from './clip'; // the clip carries its life: the type lives with the clip

export function mulberry32(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) | 0;
    let t = Math.imul(a ^ (a >>> 15), a | 1);
    t = (t + Math.imul(t ^ (t >>> 7), t | 61)) ^ t;
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

function stream(seed: number, person: number, name: keyof typeof life.seedStreams): () => number {
  return mulberry32((seed * 1000003 + person * 7919 + life.seedStreams[name]) % 4294967296);
}

export function breathValue(phase: number, inhale: number): number {
  return phase < inhale
    ? 0.5 - 0.5 * Math.cos((Math.PI * phase) / inhale)
    : 0.5 + 0.5 * Math.cos((Math.PI * (phase - inhale)) / (1 - inhale));
}

const clamp = (x: number, lo: number, hi: number) => Math.min(hi, Math.max(lo, x));

/** One person's mouth: level normalisation, attack/release, the vowel shape. */
class Mouth {
  private floor = Number.NaN;
  private peak = 0;
  private y = 0;
  private mean = Number.NaN;
  private variance = 0;
  private r = 0;

  /** Writes mouthOpen, aa, ih, ou, ee, oh to out[at..at+6). */
  step(level: number, tilt: number, voiced: boolean, speaking: boolean, out: Float32Array, at: number): void {
    const m = life.mouth;
    if (Number.isNaN(this.floor)) {
      this.floor = level;
      this.peak = level + m.minRange;
    }
    this.floor = Math.min(level, this.floor + m.floorRisePerFrame);
    this.peak = Math.max(level, this.peak - m.peakFallPerFrame, this.floor + m.minRange);
    const x = (level - this.floor - m.gate) / (this.peak - this.floor - m.gate);
    const target = speaking ? clamp(x, 0, 1) : 0;
    this.y += (target > this.y ? m.attack : m.release) * (target - this.y);
    if (voiced) {
      if (Number.isNaN(this.mean)) {
        this.mean = tilt;
        this.variance = m.tiltInitStd ** 2;
      }
      this.r = clamp((tilt - this.mean) / Math.sqrt(this.variance) / m.tiltScale, -1, 1);
      const a = 1 / m.tiltFrames;
      const d = tilt - this.mean;
      this.mean += a * d;
      this.variance = (1 - a) * (this.variance + a * d * d);
    }
    const { y, r } = this;
    const round = Math.max(0, r);
    const spread = Math.max(0, -r);
    out[at] = y;
    out[at + 1] = y * (1 - Math.abs(r));
    out[at + 2] = y * spread * (1 - y);
    out[at + 3] = y * round * (1 - y);
    out[at + 4] = y * spread * y;
    out[at + 5] = y * round * y;
  }
}

/** One person's life state, advanced one 30 fps frame at a time. */
export class PersonLife {
  private readonly mouth = new Mouth();
  private readonly rBlink: () => number;
  private readonly rSacc: () => number;
  private blinkAt = -1;
  private since = 1e9;
  private wasSpeaking = false;
  private gaze: [number, number] | null = null;
  private phase: number;
  private hold = 0;
  private sacc: [number, number] = [0, 0];

  constructor(seed: number, who: number) {
    this.rBlink = stream(seed, who, 'blink');
    this.phase = stream(seed, who, 'breathing')();
    this.rSacc = stream(seed, who, 'saccades');
  }

  /** One frame: face weights to face[at..at+7), returns the breath value; the saccade offset to sacc[sAt..sAt+2). */
  step(
    level: number,
    tilt: number,
    voiced: boolean,
    speaking: boolean,
    yaw: number,
    pitch: number,
    face: Float32Array,
    at: number,
    sacc: Float32Array,
    sAt: number,
  ): number {
    this.mouth.step(level, tilt, voiced, speaking, face, at);
    face[at + 6] = this.blink(speaking, yaw, pitch);
    const s = this.saccade();
    sacc[sAt] = s[0];
    sacc[sAt + 1] = s[1];
    return this.breath(speaking);
  }

  private blink(speaking: boolean, yaw: number, pitch: number): number {
    const b = life.blink;
    let p = (speaking ? b.perMinuteSpeaking : b.perMinuteListening) / 60 / FPS;
    if (this.gaze && Math.hypot(yaw - this.gaze[0], pitch - this.gaze[1]) > b.gazeShiftDegPerFrame)
      p = Math.max(p, b.gazeShiftProbability);
    if (this.wasSpeaking && !speaking) p = Math.max(p, b.turnEndProbability);
    this.gaze = [yaw, pitch];
    this.wasSpeaking = speaking;
    const u = this.rBlink(); // one draw every frame
    this.since += 1;
    if (this.blinkAt < 0 && this.since > b.refractoryFrames && u < p) {
      this.blinkAt = 0;
      this.since = 0;
    }
    if (this.blinkAt < 0) return 0;
    const w = b.shape[this.blinkAt];
    this.blinkAt = this.blinkAt + 1 < b.shape.length ? this.blinkAt + 1 : -1;
    return w;
  }

  private breath(speaking: boolean): number {
    const br = life.breathing;
    const v = breathValue(this.phase, br.inhaleShare);
    const rate = speaking ? br.perMinuteSpeaking : br.perMinuteListening;
    this.phase = (this.phase + rate / 60 / FPS) % 1;
    return v;
  }

  private saccade(): [number, number] {
    const s = life.saccades;
    if (this.hold <= 0) {
      const [lo, hi] = s.holdFrames;
      this.hold = lo + Math.floor(this.rSacc() * (hi - lo + 1));
      const yaw = (this.rSacc() * 2 - 1) * s.yawDeg;
      this.sacc = [yaw, (this.rSacc() * 2 - 1) * s.pitchDeg];
    }
    this.hold -= 1;
    return this.sacc;
  }
}

/** Per-frame inputs of one person: their audio's level, tilt and voicing, their marking, the model's gaze. */
export interface LifeInputs {
  frames: number;
  /** [frames × 3] each: a mix repeats its values for everyone. */
  levels: ArrayLike<number>;
  tilts: ArrayLike<number>;
  voiced: ArrayLike<number>;
  marking: ArrayLike<number>;
  /** The generated motion [frames × 132], degrees (its gaze channels). */
  motion: ArrayLike<number>;
}

export function computeLife(x: LifeInputs, seed = 0): Life {
  const n = x.frames;
  const out: Life = {
    frames: n,
    face: new Float32Array(n * PEOPLE * FACE_DIM),
    breath: new Float32Array(n * PEOPLE),
    saccade: new Float32Array(n * PEOPLE * 2),
  };
  const people = [0, 1, 2].map((p) => new PersonLife(seed, p));
  const yaw = channelIndex('gaze.yaw');
  const pitch = channelIndex('gaze.pitch');
  for (let k = 0; k < n; k++)
    for (let p = 0; p < PEOPLE; p++) {
      const i = k * PEOPLE + p;
      const g = k * MOTION_DIM + p * (MOTION_DIM / PEOPLE);
      out.breath[i] = people[p].step(
        x.levels[i],
        x.tilts[i],
        x.voiced[i] > 0,
        x.marking[i] > 0.5,
        x.motion[g + yaw],
        x.motion[g + pitch],
        out.face,
        i * FACE_DIM,
        out.saccade,
        i * 2,
      );
    }
  return out;
}

/** Each person's voice per frame, [frames × 3] each: level (mfcc0), spectral tilt (mfcc1), voicing (1 or 0). */
export interface Voices {
  frames: number;
  levels: Float32Array;
  tilts: Float32Array;
  voiced: Float32Array;
}

const VOICE_COLUMNS = () => {
  const names = featureConfig.names;
  return [life.mouth.levelFeature, life.mouth.tiltFeature, 'f0'].map((n) => names.indexOf(n));
};

/** Fill person p's columns of `v` from one recording's features [n × 33] (frames past its end stay silent). */
function fillVoice(v: Voices, p: number, features: Float32Array, n: number): void {
  const [lv, tl, f0] = VOICE_COLUMNS();
  const dim = featureConfig.names.length;
  for (let k = 0; k < Math.min(n, v.frames); k++) {
    const i = k * PEOPLE + p;
    v.levels[i] = features[k * dim + lv];
    v.tilts[i] = features[k * dim + tl];
    v.voiced[i] = features[k * dim + f0] > 0 ? 1 : 0;
  }
}

const silentVoices = (frames: number): Voices => ({
  frames,
  levels: new Float32Array(frames * PEOPLE),
  tilts: new Float32Array(frames * PEOPLE),
  voiced: new Float32Array(frames * PEOPLE),
});

/** Everyone's voice from one mix's features [frames × 33]: the same for all (whoever is marked mouths it). */
export function mixVoices(features: Float32Array, frames: number): Voices {
  const v = silentVoices(frames);
  for (let p = 0; p < PEOPLE; p++) fillVoice(v, p, features, frames);
  return v;
}

/** Each person's voice from their own recording's features (P1, P2, P3; a missing or shorter one is silent). */
export function trackVoices(tracks: { data: Float32Array; frames: number }[], frames: number): Voices {
  const v = silentVoices(frames);
  for (const [p, t] of tracks.slice(0, PEOPLE).entries()) fillVoice(v, p, t.data, t.frames);
  return v;
}

/** Life from the voices, the marking [frames × 3] and the generated motion [frames × 132]. */
export function lifeFromVoices(v: Voices, marking: Float32Array, motion: Float32Array, frames: number, seed = 0): Life {
  const n = Math.min(frames, v.frames, Math.floor(marking.length / PEOPLE), Math.floor(motion.length / MOTION_DIM));
  return computeLife({ frames: n, levels: v.levels, tilts: v.tilts, voiced: v.voiced, marking, motion }, seed);
}

/** Life from one recording's features [frames × 33] (the mix: whoever is marked speaking mouths it). */
export function lifeFromFeatures(
  features: Float32Array,
  marking: Float32Array,
  motion: Float32Array,
  frames: number,
  seed = 0,
): Life {
  return lifeFromVoices(mixVoices(features, frames), marking, motion, frames, seed);
}

const ADD = Object.entries(breathingAmplitudes).map(([ch, amp]) => [channelIndex(ch), amp] as const);
const YAW = channelIndex('gaze.yaw');
const PITCH = channelIndex('gaze.pitch');

/** Add person p's breathing and saccades at frame k to their 44 channels `pose`, where turned on. */
export function applyLife(pose: Float32Array, l: Life, p: number, k: number, on: LifeToggles): void {
  if (k < 0 || k >= l.frames) return;
  const i = k * PEOPLE + p;
  if (on.breathing) for (const [c, amp] of ADD) pose[c] += amp * l.breath[i];
  if (on.blinks) {
    pose[YAW] += l.saccade[i * 2];
    pose[PITCH] += l.saccade[i * 2 + 1];
  }
}

/** Person p's 7 face weights at frame k into out, with the features turned off zeroed. */
export function faceAt(l: Life | null, p: number, k: number, on: LifeToggles, out: Float32Array): Float32Array {
  out.fill(0);
  if (!l || k < 0 || k >= l.frames) return out;
  const at = (k * PEOPLE + p) * FACE_DIM;
  if (on.mouths) for (let c = 0; c < 6; c++) out[c] = l.face[at + c];
  if (on.blinks) out[6] = l.face[at + 6];
  return out;
}

/** The face channel names of a frame: 'p0.face.mouthOpen' … 'p2.face.blink' (contracts/life.json). */
export function faceChannelNames(): string[] {
  return [0, 1, 2].flatMap((p) => life.faceChannels.map((c) => `p${p}.face.${c}`));
}

/**
 * The motion as the stage shows it: the generator's output with the breathing and saccades added (where turned
 * on), and the face weights [frames × 3 × 7] with the features turned off zeroed. What every export writes.
 */
export function shownMotion(clip: MotionClip, on: LifeToggles): { data: Float32Array; face: Float32Array | null } {
  const l = clip.life;
  if (!l) return { data: clip.data, face: null };
  const data = clip.data.slice();
  const face = new Float32Array(clip.frames * PEOPLE * FACE_DIM);
  const w = new Float32Array(FACE_DIM);
  const per = MOTION_DIM / PEOPLE;
  for (let k = 0; k < clip.frames; k++)
    for (let p = 0; p < PEOPLE; p++) {
      applyLife(data.subarray(k * MOTION_DIM + p * per, k * MOTION_DIM + (p + 1) * per), l, p, k, on);
      face.set(faceAt(l, p, k, on, w), (k * PEOPLE + p) * FACE_DIM);
    }
  return { data, face };
}
