/** What the stage needs of an avatar, procedural or VRM: a root to place, a pose from 44 channels, a per-frame update. */
import type * as THREE from 'three';
import { applyPose } from './driver';
import { buildAvatar, type Look } from './rig';

export interface StageAvatar {
  kind: 'procedural' | 'vrm';
  /** Shown in the page: "built-in" or the VRM's title and file name. */
  label: string;
  root: THREE.Object3D;
  /** Set the pose from one interlocutor's 44 channels (degrees). */
  pose(ch: ArrayLike<number>): void;
  update(dt: number): void;
  /** Set the face from the 7 weights of contracts/life.json (mouthOpen, aa, ih, ou, ee, oh, blink), each 0–1. */
  face(w: ArrayLike<number>): void;
  /** Face expressions this avatar lacks (a VRM without some of aa, ih, ou, ee, oh, blink): those are skipped. */
  missingExpressions?: readonly string[];
  /** The VRM expressions the face drives and their weights now (a VRM only). */
  expressionWeights?(): Record<string, number>;
  /** A humanoid bone by its VRM name (for tests and tools), or null. */
  bone(name: string): THREE.Object3D | null;
  /** The node that is rendered for that bone (a VRM's raw bone; the same node for the built-in avatar). */
  rawBone(name: string): THREE.Object3D | null;
  dispose(): void;
}

export function proceduralAvatar(color: number, look?: Look): StageAvatar {
  const a = buildAvatar(color, look);
  const lookup = (n: string) => a.bones.get(n) ?? null;
  return {
    kind: 'procedural',
    label: 'built-in',
    root: a.root,
    pose: (ch) => applyPose(lookup, ch),
    update: () => {},
    face: (w) => a.face.set(w),
    bone: lookup,
    rawBone: lookup,
    dispose: () => {
      a.mesh.geometry.dispose();
      a.face.dispose();
      (a.mesh.material as THREE.Material).dispose();
    },
  };
}
