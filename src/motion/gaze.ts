/**
 * Where an interlocutor looks: the one definition of gaze (contracts/geometry.json),
 * the same in export/s2m/shared/geometry.py and checked on the shared vectors
 * tests/vectors/gaze.json. Forward kinematics from the seat along
 * hips → spine → chest → upperChest → neck → head (offsets from
 * contracts/skeleton.json, each joint's Euler x, y, z degrees in order 'YXZ'
 * relative to the T-pose), then the eyes: the ray starts at the midpoint of the
 * eyes and points along +Z turned by the eyes' (yaw, pitch). p looks at q when
 * the ray is within the contract's tolerance of the line to q's eye midpoint.
 * Pure numbers: no three.js, no DOM (the stage draws what this computes).
 */
import { CHANNELS, geometry, jointOffset, PEOPLE, seatFacingRad, seatPosition, skeleton } from '../contracts';

export type Vec3 = [number, number, number];
/** A 3×3 rotation, row-major. */
type Mat3 = number[];

export interface GazeRay {
  /** Midpoint of the eyes, world metres. */
  origin: Vec3;
  /** Unit direction of the gaze, world. */
  dir: Vec3;
}

const D2R = Math.PI / 180;
/** Tolerance of "looks at", degrees (contracts/geometry.json). */
export const LOOK_AT_TOLERANCE_DEG = geometry.gaze.lookAtToleranceDeg;

const offsetOf = (name: string): Vec3 => {
  const b = skeleton.bones.find((x) => x.name === name);
  if (!b) throw new Error(`contracts/skeleton.json has no bone "${name}" (contracts/geometry.json names it)`);
  return b.offset;
};
const CHAIN = geometry.gaze.chain.map((name) => ({ offset: offsetOf(name), at: jointOffset(name) }));
const EYES: Vec3 = [0, 1, 2].map(
  (i) => geometry.gaze.eyes.reduce((s, e) => s + offsetOf(e)[i], 0) / geometry.gaze.eyes.length,
) as Vec3;
const GAZE_AT = jointOffset('gaze');

function mul(a: Mat3, b: Mat3): Mat3 {
  const o = new Array<number>(9);
  for (let r = 0; r < 3; r++)
    for (let c = 0; c < 3; c++) o[3 * r + c] = a[3 * r] * b[c] + a[3 * r + 1] * b[3 + c] + a[3 * r + 2] * b[6 + c];
  return o;
}
const apply = (m: Mat3, v: Vec3): Vec3 => [
  m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
  m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
  m[6] * v[0] + m[7] * v[1] + m[8] * v[2],
];
const rotY = (a: number): Mat3 => [Math.cos(a), 0, Math.sin(a), 0, 1, 0, -Math.sin(a), 0, Math.cos(a)];
const rotX = (a: number): Mat3 => [1, 0, 0, 0, Math.cos(a), -Math.sin(a), 0, Math.sin(a), Math.cos(a)];
const rotZ = (a: number): Mat3 => [Math.cos(a), -Math.sin(a), 0, Math.sin(a), Math.cos(a), 0, 0, 0, 1];

/** The rotation of Euler angles (x, y, z) in degrees, order 'YXZ' (three.js): R = Ry · Rx · Rz. */
export function eulerYXZ(xDeg: number, yDeg: number, zDeg: number): Mat3 {
  return mul(mul(rotY(yDeg * D2R), rotX(xDeg * D2R)), rotZ(zDeg * D2R));
}

/** Gaze ray of interlocutor p from p's own 44 channels (degrees). */
export function gazeRay(p: number, ch: ArrayLike<number>): GazeRay {
  let r = rotY(seatFacingRad(p));
  const pos = seatPosition(p);
  const add = (v: Vec3) => {
    for (let i = 0; i < 3; i++) pos[i] += v[i];
  };
  for (const j of CHAIN) {
    add(apply(r, j.offset));
    r = mul(r, eulerYXZ(ch[j.at], ch[j.at + 1], ch[j.at + 2]));
  }
  add(apply(r, EYES));
  const eyes = eulerYXZ(ch[GAZE_AT + 1], ch[GAZE_AT], 0); // (pitch about X, yaw about Y)
  const d = apply(mul(r, eyes), geometry.gaze.forward);
  const n = Math.hypot(...d);
  return { origin: pos, dir: [d[0] / n, d[1] / n, d[2] / n] };
}

/** Angle (degrees) between a ray and the line from its origin to `target`. */
export function angleToDeg(ray: GazeRay, target: Vec3): number {
  const v = [target[0] - ray.origin[0], target[1] - ray.origin[1], target[2] - ray.origin[2]];
  const d = ray.dir;
  const dot = v[0] * d[0] + v[1] * d[1] + v[2] * d[2];
  const cross = Math.hypot(v[1] * d[2] - v[2] * d[1], v[2] * d[0] - v[0] * d[2], v[0] * d[1] - v[1] * d[0]);
  return Math.atan2(cross, dot) / D2R; // atan2, not acos: exact near 0°
}

/** p's 44 channels inside a frame of 132. */
const person = (frame: ArrayLike<number>, p: number): ArrayLike<number> =>
  Array.prototype.slice.call(frame, p * CHANNELS, (p + 1) * CHANNELS) as number[];

/** For one frame of 132 channels: the angle (degrees) between p's gaze and each q's eye midpoint (NaN for q = p). */
export function gazeAngles(frame: ArrayLike<number>, p: number): number[] {
  const rays = Array.from({ length: PEOPLE }, (_, q) => gazeRay(q, person(frame, q)));
  return rays.map((rq, q) => (q === p ? Number.NaN : angleToDeg(rays[p], rq.origin)));
}

/** Whom p looks at in a frame of 132 channels (the nearest within the tolerance), or −1. */
export function lookedAt(frame: ArrayLike<number>, p: number, toleranceDeg = LOOK_AT_TOLERANCE_DEG): number {
  const a = gazeAngles(frame, p);
  let best = -1;
  for (let q = 0; q < PEOPLE; q++) if (q !== p && a[q] < toleranceDeg && (best < 0 || a[q] < a[best])) best = q;
  return best;
}
