/**
 * Drives humanoid bones from one interlocutor's 44 channels: each joint's
 * (x, y, z) degrees become the bone's local rotation (Euler order 'YXZ')
 * relative to the T-pose; gaze (yaw, pitch) rotates both eyes. The one driver
 * of procedural and VRM avatars (through `BoneLookup` and `DriveOptions`).
 */
import * as THREE from 'three';
import { layout } from '../contracts';

export type BoneLookup = (vrmBoneName: string) => THREE.Object3D | null | undefined;

export interface DriveOptions {
  /** VRM 0.x normalised bones face −Z: negate x and z of every rotation (docs/field-notes.md). */
  mirrorZ?: boolean;
  /** Where gaze goes instead of the eye bones (a VRM's lookAt), degrees. */
  gaze?: (yawDeg: number, pitchDeg: number) => void;
}

const D2R = Math.PI / 180;
const euler = new THREE.Euler();

export function applyPose(lookup: BoneLookup, ch: ArrayLike<number>, opts: DriveOptions = {}): void {
  let off = 0;
  for (const j of layout.joints) {
    if (j.name === 'gaze') {
      if (opts.gaze) {
        opts.gaze(ch[off], ch[off + 1]);
        off += j.axes.length;
        continue;
      }
      euler.set(ch[off + 1] * D2R, ch[off] * D2R, 0, 'YXZ'); // (pitch about X, yaw about Y)
    } else {
      euler.set(ch[off] * D2R, ch[off + 1] * D2R, ch[off + 2] * D2R, 'YXZ');
    }
    for (const b of j.bones) {
      const node = lookup(b);
      if (!node) continue;
      node.quaternion.setFromEuler(euler);
      if (opts.mirrorZ) {
        node.quaternion.x = -node.quaternion.x;
        node.quaternion.z = -node.quaternion.z;
      }
    }
    off += j.axes.length;
  }
}
