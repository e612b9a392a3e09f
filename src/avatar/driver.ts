/**
 * Drives humanoid bones from one interlocutor's 44 channels: each joint's
 * (x, y, z) degrees become the bone's local rotation (Euler order 'YXZ')
 * relative to the T-pose; gaze (yaw, pitch) rotates both eyes. The same
 * driver serves procedural and VRM avatars (through `BoneLookup`).
 */
import * as THREE from 'three';
import { layout } from '../contracts';

export type BoneLookup = (vrmBoneName: string) => THREE.Object3D | null | undefined;

const D2R = Math.PI / 180;
const euler = new THREE.Euler();

export function applyPose(lookup: BoneLookup, ch: ArrayLike<number>): void {
  let off = 0;
  for (const j of layout.joints) {
    if (j.name === 'gaze') {
      euler.set(ch[off + 1] * D2R, ch[off] * D2R, 0, 'YXZ'); // (pitch about X, yaw about Y)
    } else {
      euler.set(ch[off] * D2R, ch[off + 1] * D2R, ch[off + 2] * D2R, 'YXZ');
    }
    for (const b of j.bones) lookup(b)?.quaternion.setFromEuler(euler);
    off += j.axes.length;
  }
}
