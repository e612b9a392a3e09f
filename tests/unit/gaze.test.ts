/**
 * One definition of gaze (contracts/geometry.json): src/motion/gaze.ts against
 * the Python twin's vectors (tests/vectors/gaze.json, python -m s2m.shared.geometry),
 * and against the avatar the stage draws — the procedural avatar's eye bones,
 * posed by the stage's driver and placed at its seat by three.js — so that the
 * metric, the stage's gaze arrows and the browser's gaze test agree.
 */
import { readFileSync } from 'node:fs';
import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import { applyPose } from '../../src/avatar/driver';
import { buildAvatar } from '../../src/avatar/rig';
import {
  CHANNELS,
  groupSeatAzimuthDeg,
  groupSeatPosition,
  groupSeatYawTable,
  MAX_PEOPLE,
  MIN_PEOPLE,
  MOTION_DIM,
  PEOPLE,
  seatFacingDeg,
  seatFacingRad,
  seatPosition,
} from '../../src/contracts';
import { angleToDeg, gazeAngles, gazeRay, LOOK_AT_TOLERANCE_DEG, lookedAt } from '../../src/motion/gaze';
import { movingMotion } from './motion-fixture';
import { TOLERANCES } from './tolerances';

const TOL = TOLERANCES.gaze;

interface VectorFrame {
  name: string;
  motion: number[];
  origin: number[][];
  dir: number[][];
  anglesDeg: (number | null)[][];
  lookedAt: number[];
}
const vec = JSON.parse(readFileSync('tests/vectors/gaze.json', 'utf8')) as {
  toleranceDeg: number;
  frames: VectorFrame[];
};

const own = (frame: ArrayLike<number>, p: number) =>
  Array.from({ length: CHANNELS }, (_, i) => frame[p * CHANNELS + i] as number);

describe('gaze: the same numbers as the Python twin (tests/vectors/gaze.json)', () => {
  it('uses the tolerance of the contract', () => {
    expect(LOOK_AT_TOLERANCE_DEG).toBe(vec.toleranceDeg);
  });
  for (const f of vec.frames)
    it(f.name, () => {
      expect(f.motion).toHaveLength(MOTION_DIM);
      for (let p = 0; p < PEOPLE; p++) {
        const r = gazeRay(p, own(f.motion, p));
        for (let i = 0; i < 3; i++) {
          expect(Math.abs(r.origin[i] - f.origin[p][i])).toBeLessThanOrEqual(TOL.positionAbsolute);
          expect(Math.abs(r.dir[i] - f.dir[p][i])).toBeLessThanOrEqual(TOL.positionAbsolute);
        }
        gazeAngles(f.motion, p).forEach((a, q) => {
          const want = f.anglesDeg[p][q];
          if (want === null) expect(a).toBeNaN();
          else expect(Math.abs(a - want)).toBeLessThanOrEqual(TOL.angleDegAbsolute);
        });
        expect(lookedAt(f.motion, p)).toBe(f.lookedAt[p]);
      }
    });
});

describe('gaze: the avatar the stage draws agrees with the definition', () => {
  it('eye midpoint and eye direction of the posed procedural avatar at its seat (≤ 1e-6)', () => {
    const clip = movingMotion(25);
    let worstPos = 0;
    let worstDeg = 0;
    for (let p = 0; p < PEOPLE; p++) {
      const a = buildAvatar(0x888888);
      const seat = new THREE.Group();
      seat.position.set(...seatPosition(p));
      seat.rotation.y = seatFacingRad(p); // as the stage places it
      seat.add(a.root);
      for (let k = 0; k < clip.frames; k++) {
        const ch = clip.data.subarray(k * MOTION_DIM + p * CHANNELS, k * MOTION_DIM + (p + 1) * CHANNELS);
        applyPose((n) => a.bones.get(n), ch);
        seat.updateMatrixWorld(true);
        const l = a.bones.get('leftEye')!.getWorldPosition(new THREE.Vector3());
        const r = a.bones.get('rightEye')!.getWorldPosition(new THREE.Vector3());
        const mid = l.add(r).multiplyScalar(0.5);
        const q = a.bones.get('leftEye')!.getWorldQuaternion(new THREE.Quaternion());
        const dir = new THREE.Vector3(0, 0, 1).applyQuaternion(q);
        const ray = gazeRay(p, ch);
        worstPos = Math.max(worstPos, mid.distanceTo(new THREE.Vector3(...ray.origin)));
        worstDeg = Math.max(worstDeg, (dir.angleTo(new THREE.Vector3(...ray.dir)) * 180) / Math.PI);
      }
    }
    expect(worstPos).toBeLessThan(1e-6);
    expect(worstDeg).toBeLessThan(1e-4);
  });

  it('seat facing: +Z turned by seatFacingDeg points at the centre', () => {
    for (let p = 0; p < PEOPLE; p++) {
      const a = (seatFacingDeg(p) * Math.PI) / 180;
      const [x, , z] = seatPosition(p);
      const n = Math.hypot(x, z);
      expect(Math.sin(a)).toBeCloseTo(-x / n, 12);
      expect(Math.cos(a)).toBeCloseTo(-z / n, 12);
    }
  });

  it('angleToDeg: straight ahead is 0°, sideways 90°', () => {
    const ray = { origin: [0, 0, 0] as [number, number, number], dir: [0, 0, 1] as [number, number, number] };
    expect(angleToDeg(ray, [0, 0, 2])).toBeCloseTo(0, 12);
    expect(angleToDeg(ray, [3, 0, 0])).toBeCloseTo(90, 12);
  });
});

describe('group seats: the same numbers as the Python twin (tests/vectors/gaze.json groups)', () => {
  const groups = (
    JSON.parse(readFileSync('tests/vectors/gaze.json', 'utf8')) as {
      groups: { n: number; azimuthDeg: number[]; positions: number[][]; yawToDeg: number[][] }[];
    }
  ).groups;

  it('covers every size the seats hold', () => {
    expect(groups.map((g) => g.n)).toEqual(
      Array.from({ length: MAX_PEOPLE - MIN_PEOPLE + 1 }, (_, i) => i + MIN_PEOPLE),
    );
  });

  it.each(groups.map((g) => [g.n, g] as const))('n = %i: azimuths and positions', (n, g) => {
    for (let p = 0; p < n; p++) {
      expect(groupSeatAzimuthDeg(p, n)).toBeCloseTo(g.azimuthDeg[p], 12);
      const at = groupSeatPosition(p, n);
      for (let k = 0; k < 3; k++) expect(at[k]).toBeCloseTo(g.positions[p][k], 12);
    }
  });

  it.each(groups.map((g) => [g.n, g] as const))('n = %i: the yaw at which each sees each other', (n, g) => {
    const yaw = groupSeatYawTable(n);
    for (let p = 0; p < n; p++) for (let q = 0; q < n; q++) expect(yaw[p * n + q]).toBeCloseTo(g.yawToDeg[p][q], 4);
  });

  it('three people sit exactly on the three seats', () => {
    for (let p = 0; p < 3; p++) expect(groupSeatPosition(p, 3)).toEqual(seatPosition(p));
  });

  it('a group the seats cannot hold is refused, naming the sizes', () => {
    expect(() => groupSeatPosition(0, 9)).toThrow(/2 to 8 people, not 9/);
    expect(() => groupSeatPosition(0, 1)).toThrow(RangeError);
  });
});
