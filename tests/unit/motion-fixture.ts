/** Test motion and the rotation the layout means by a joint's channels (shared by the export tests). */
import * as THREE from 'three';
import { CHANNELS, layout, MOTION_DIM } from '../../src/contracts';
import type { MotionClip } from '../../src/motion/clip';

/** A motion with every channel moving inside its joint limits. */
export function movingMotion(frames: number): MotionClip {
  const data = new Float32Array(frames * MOTION_DIM);
  for (let k = 0; k < frames; k++)
    for (let p = 0; p < 3; p++) {
      let c = 0;
      for (const j of layout.joints)
        for (const [lo, hi] of j.limitsDeg) {
          const u = 0.5 + 0.45 * Math.sin(0.13 * k + 0.7 * c + p);
          data[k * MOTION_DIM + p * CHANNELS + c] = lo + u * (hi - lo);
          c++;
        }
    }
  return { frames, data };
}

const D2R = Math.PI / 180;

/** The local rotation of joint `joint` for its channels `ch` (degrees): Euler YXZ of (x, y, z); gaze is (pitch, yaw). */
export function jointQuaternion(joint: string, ch: ArrayLike<number>): THREE.Quaternion {
  const e =
    joint === 'gaze'
      ? new THREE.Euler(ch[1] * D2R, ch[0] * D2R, 0, 'YXZ')
      : new THREE.Euler(ch[0] * D2R, ch[1] * D2R, ch[2] * D2R, 'YXZ');
  return new THREE.Quaternion().setFromEuler(e);
}
