/**
 * The conversation as one glTF binary (.glb) for Unity, Unreal, Blender and
 * web viewers: the three built-in avatars (skinned meshes, VRM bone names
 * prefixed P1_/P2_/P3_) standing at their seats, and one animation clip
 * "conversation" with a rotation track per driven bone at 30 fps. The bone
 * rotations come from the stage's own driver (applyPose), so the file moves
 * exactly as the page does; the faces (mouths, eyelids) are keyed too when the motion has them.
 */
import * as THREE from 'three';
import { GLTFExporter } from 'three/examples/jsm/exporters/GLTFExporter.js';
import { applyPose } from '../avatar/driver';
import type { Face } from '../avatar/face';
import { buildAvatar } from '../avatar/rig';
import { CHANNELS, FPS, layout, MOTION_DIM, PEOPLE, seatFacingRad, seatPosition } from '../contracts';
import type { MotionClip } from '../motion/clip';
import { FACE_DIM } from '../motion/life';
import { requireMotion } from './require-motion';

const DRIVEN = [...new Set(layout.joints.flatMap((j) => j.bones))];

/**
 * The scene and its animation; `face` [frames × 3 × 7] (src/motion/life.ts shownMotion) keys the built-in faces:
 * the mouth's lips and opening by scale, the eyelids by rotation.
 */
export function conversationScene(
  clip: MotionClip,
  colors: number[],
  face: Float32Array | null = null,
): { scene: THREE.Scene; animation: THREE.AnimationClip } {
  requireMotion(clip);
  const scene = new THREE.Scene();
  const tracks: THREE.KeyframeTrack[] = [];
  const times = Float32Array.from({ length: clip.frames }, (_, k) => k / FPS);
  for (let p = 0; p < PEOPLE; p++) {
    const a = buildAvatar(colors[p]);
    a.root.name = `P${p + 1}`;
    a.mesh.name = `P${p + 1}_body`;
    const [x, y, z] = seatPosition(p);
    a.root.position.set(x, y, z);
    a.root.rotation.y = seatFacingRad(p);
    for (const [name, bone] of a.bones) bone.name = `P${p + 1}_${name}`;
    scene.add(a.root);
    const values = new Map(DRIVEN.map((n) => [n, new Float32Array(clip.frames * 4)]));
    const lookup = (n: string) => a.bones.get(n);
    for (let k = 0; k < clip.frames; k++) {
      applyPose(lookup, clip.data.subarray(k * MOTION_DIM + p * CHANNELS, k * MOTION_DIM + (p + 1) * CHANNELS));
      for (const n of DRIVEN) a.bones.get(n)!.quaternion.toArray(values.get(n)!, k * 4);
    }
    for (const n of DRIVEN)
      tracks.push(new THREE.QuaternionKeyframeTrack(`P${p + 1}_${n}.quaternion`, times, values.get(n)!));
    for (const n of DRIVEN) a.bones.get(n)!.quaternion.identity(); // the rest pose is the T-pose
    if (face) tracks.push(...faceTracks(a.face, p, face, times));
  }
  return { scene, animation: new THREE.AnimationClip('conversation', clip.frames / FPS, tracks) };
}

function faceTracks(f: Face, p: number, face: Float32Array, times: Float32Array): THREE.KeyframeTrack[] {
  const n = times.length;
  f.moving.forEach((o, i) => {
    o.name = `P${p + 1}_face${i}`;
  });
  const scales = f.moving.map(() => new Float32Array(n * 3));
  const turns = f.moving.map(() => new Float32Array(n * 4));
  for (let k = 0; k < n; k++) {
    f.set(face.subarray((k * PEOPLE + p) * FACE_DIM, (k * PEOPLE + p + 1) * FACE_DIM));
    f.moving.forEach((o, i) => {
      o.scale.toArray(scales[i], k * 3);
      o.quaternion.toArray(turns[i], k * 4);
    });
  }
  f.set(new Float32Array(FACE_DIM));
  return f.moving.flatMap((o, i) => [
    new THREE.VectorKeyframeTrack(`${o.name}.scale`, times, scales[i]),
    new THREE.QuaternionKeyframeTrack(`${o.name}.quaternion`, times, turns[i]),
  ]);
}

export async function writeGlb(
  clip: MotionClip,
  colors: number[],
  face: Float32Array | null = null,
): Promise<ArrayBuffer> {
  const { scene, animation } = conversationScene(clip, colors, face);
  const out = await new GLTFExporter().parseAsync(scene, { binary: true, animations: [animation] });
  return out as ArrayBuffer;
}
