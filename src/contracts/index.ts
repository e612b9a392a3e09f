/**
 * The shared contracts (contracts/*.json), read by the TypeScript side.
 * The JSON files are the single source of truth; export/s2m/shared/contracts.py reads
 * the same files. Nothing here restates a number the JSON holds.
 */

import featuresJson from '../../contracts/features.json';
import ioJson from '../../contracts/generator-io.json';
import geometryJson from '../../contracts/geometry.json';
import metaJson from '../../contracts/model-meta.json';
import layoutJson from '../../contracts/motion-layout.json';
import skeletonJson from '../../contracts/skeleton.json';
import speechLevelJson from '../../contracts/speech-level.json';
import studyJson from '../../contracts/study.json';
import vadJson from '../../contracts/vad-io.json';

export interface JointSpec {
  name: string;
  bones: string[];
  axes: string[];
  limitsDeg: [number, number][];
}

export const layout = layoutJson as unknown as {
  fps: number;
  interlocutors: number;
  channelsPerInterlocutor: number;
  eulerOrder: 'YXZ';
  joints: JointSpec[];
  armChannels: { start: number; end: number };
  seats: { radius: number; azimuthDeg: number[] };
  groups: { minPeople: number; maxPeople: number };
};

export interface FeatureConfig {
  sampleRate: number;
  fps: number;
  names: string[];
  mfcc: { bufferSize: number; melBands: number; numberOfMFCCCoefficients: number; windowingFunction: string };
  f0: { bufferSize: number; threshold: number; fminHz: number; fmaxHz: number; rmsGate: number };
}

export const featureConfig = featuresJson as unknown as FeatureConfig;

/** The level the generator hears (contracts/speech-level.json): recordings are scaled to it before features. */
export const speechLevel = speechLevelJson as unknown as {
  blockSamples: number;
  percentile: number;
  targetDb: number;
  silenceDb: number;
  minGainDb: number;
  maxGainDb: number;
  live: { historySeconds: number; minSeconds: number; headroomDb: number };
};

export const generatorIO = ioJson as unknown as {
  windowFrames: number;
  inferenceHop: number;
  trainingHop: number;
  inferenceBatch: number;
  inputs: { name: string; dtype: string; shape: (string | number)[] }[];
  outputs: { name: string; dtype: string; shape: (string | number)[] }[];
  /** A take's noise, the third input of models whose metadata states sizes.noise > 0 (src/inference/noise.ts). */
  noise: {
    name: string;
    knotFrames: number;
    maxChannels: number;
    hash: { seed: number; channel: number; knot: number; draw: number };
  };
};

/** The voice-activity model's interface (contracts/vad-io.json). */
export const vadIO = vadJson as unknown as {
  frameSamples: number;
  contextSamples: number;
  stateShape: number[];
  rearm: { seconds: number; belowP: number };
};
/** Silero v5's frame: 512 samples of 16 kHz audio (32 ms). */
export const VAD_FRAME = vadIO.frameSamples;

/** Post-processing settings a model's metadata carries (contracts/model-meta.json has the defaults). */
export interface PostConfig {
  savgolWindow: number;
  savgolOrder: number;
  concatEpsilon: number;
  overlap: number;
  join?: 'algorithm1' | 'crossfade';
}

export const metaFormat = metaJson as unknown as {
  format: string;
  required: string[];
  variants: ModelVariant[];
  post: PostConfig;
  /** Generator structures (sizes.arch) and the sizes each one's metadata must state as positive integers. */
  structures: Record<string, string[]>;
  /** A causal generator's lookahead bound (frames). */
  causal: { maxLookahead: number; structures: string[] };
  /** The structures that may take a take's noise input (sizes.noise). */
  noise: { structures: string[] };
};

/** How the generator's weights are stored: as exported, or int8 by python -m s2m.tools.quantize. */
export type ModelVariant = 'float32' | 'int8';

/** Where people look (contracts/geometry.json; src/motion/gaze.ts implements it). */
export const geometry = geometryJson as unknown as {
  seatFacingOffsetDeg: number;
  gaze: { chain: string[]; eyes: string[]; forward: [number, number, number]; lookAtToleranceDeg: number };
};

/** The skeleton (contracts/skeleton.json): bone names, parents, T-pose offsets from the parent in metres. */
export const skeleton = skeletonJson as unknown as {
  bones: { name: string; parent: string | null; offset: [number, number, number] }[];
};

export const FPS = layout.fps;
export const PEOPLE = layout.interlocutors;
/** The sizes of conversation the seats can hold (contracts/motion-layout.json groups). */
export const MIN_PEOPLE = layout.groups.minPeople;
export const MAX_PEOPLE = layout.groups.maxPeople;
export const CHANNELS = layout.channelsPerInterlocutor;
export const MOTION_DIM = PEOPLE * CHANNELS;
export const SPEECH_DIM = featureConfig.names.length;
export const WINDOW = generatorIO.windowFrames;

/** The 44 channel names of one interlocutor, e.g. 'gaze.yaw', 'head.x'. */
export function channelNames(): string[] {
  const names = layout.joints.flatMap((j) => j.axes.map((a) => `${j.name}.${a}`));
  if (names.length !== CHANNELS)
    throw new Error('contracts/motion-layout.json: joints disagree with channelsPerInterlocutor');
  return names;
}

/** The 132 channel names of a frame: 'p0.gaze.yaw' … 'p2.rightHand.z'. */
/** Index of one channel ('gaze.yaw', 'chest.x') among an interlocutor's 44; throws on an unknown name. */
export function channelIndex(name: string): number {
  const i = channelNames().indexOf(name);
  if (i < 0) throw new Error(`no motion channel ${name} (contracts/motion-layout.json)`);
  return i;
}

export function allChannelNames(): string[] {
  const per = channelNames();
  return Array.from({ length: PEOPLE }, (_, p) => per.map((c) => `p${p}.${c}`)).flat();
}

/** World position [x, y, z] (metres) of seat p. */
export function seatPosition(p: number): [number, number, number] {
  const a = (layout.seats.azimuthDeg[p] * Math.PI) / 180;
  return [layout.seats.radius * Math.sin(a), 0, layout.seats.radius * Math.cos(a)];
}

/** Throws a RangeError unless n people can be seated (contracts/motion-layout.json groups). */
export function checkGroup(n: number): void {
  if (!Number.isInteger(n) || n < MIN_PEOPLE || n > MAX_PEOPLE)
    throw new RangeError(`A conversation has ${MIN_PEOPLE} to ${MAX_PEOPLE} people, not ${n}.`);
}

/** Azimuth (degrees, in (−180, 180]) of seat p in a group of n; n = 3 gives the three seats' exactly. */
export function groupSeatAzimuthDeg(p: number, n: number): number {
  checkGroup(n);
  const a = 180 + ((n - 1) / 2 - p) * (360 / n);
  return a > 180 ? a - 360 : a;
}

/** Distance (metres) of a group of n's seats from the centre: neighbours as far apart as the three seats. */
export function groupRadius(n: number): number {
  checkGroup(n);
  const s = (d: number) => Math.sin((d * Math.PI) / 180);
  return (layout.seats.radius * s(60)) / s(180 / n);
}

/** World position [x, y, z] (metres) of seat p in a group of n. */
export function groupSeatPosition(p: number, n: number): [number, number, number] {
  const a = (groupSeatAzimuthDeg(p, n) * Math.PI) / 180;
  const r = groupRadius(n);
  return [r * Math.sin(a), 0, r * Math.cos(a)];
}

/**
 * [n × n] yaw (degrees) at which seat p sees seat q in a group of n, relative to p's forward (to the centre); 0 on
 * the diagonal. The group generator's seat input (twin: seat_yaw_table in export/s2m/shared/geometry.py).
 */
export function groupSeatYawTable(n: number): Float32Array {
  const out = new Float32Array(n * n);
  const pos = Array.from({ length: n }, (_, p) => groupSeatPosition(p, n));
  for (let p = 0; p < n; p++) {
    const len = Math.hypot(pos[p][0], pos[p][2]);
    const fwd = [-pos[p][0] / len, -pos[p][2] / len]; // x, z
    const left = [fwd[1], -fwd[0]]; // local +X in world (x, z)
    for (let q = 0; q < n; q++) {
      if (q === p) continue;
      const d = [pos[q][0] - pos[p][0], pos[q][2] - pos[p][2]];
      out[p * n + q] = (Math.atan2(d[0] * left[0] + d[1] * left[1], d[0] * fwd[0] + d[1] * fwd[1]) * 180) / Math.PI;
    }
  }
  return out;
}

/** Yaw (degrees, about +Y) that turns seat p's root from facing +Z to facing the centre. */
export function seatFacingDeg(p: number): number {
  return layout.seats.azimuthDeg[p] + geometry.seatFacingOffsetDeg;
}

/** seatFacingDeg in radians. */
export function seatFacingRad(p: number): number {
  return (seatFacingDeg(p) * Math.PI) / 180;
}

/** Index of the first channel of a joint inside one interlocutor's 44. */
export function jointOffset(name: string): number {
  let off = 0;
  for (const j of layout.joints) {
    if (j.name === name) return off;
    off += j.axes.length;
  }
  throw new Error(`unknown joint ${name}`);
}

/** The study host's shared constants (contracts/study.json; export/s2m/study reads the same file). */
export const studyContract = studyJson as unknown as {
  format: string;
  scales: Record<string, string[]>;
  scaleLabels: Record<string, string>;
  events: string[];
  tokenHeader: string;
  /** A trial's side or note: {trial} its id, {name} the opaque name; the page adds .f32, .webm or .png. */
  trialFile: string;
};
