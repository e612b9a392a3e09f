/**
 * The conversation as one glTF binary (.glb) for Unity, Unreal, Blender and
 * web viewers: the three built-in avatars (skinned meshes, VRM bone names
 * prefixed P1_/P2_/P3_) standing at their seats, and one animation clip
 * "conversation" with a rotation track per driven bone at 30 fps. The bone
 * rotations come from the stage's own driver (applyPose), so the file moves
 * exactly as the page does.
 */
import * as THREE from 'three';
import { GLTFExporter } from 'three/examples/jsm/exporters/GLTFExporter.js';
import { applyPose } from '../avatar/driver';
import { buildAvatar } from '../avatar/rig';
import { CHANNELS, FPS, layout, MOTION_DIM, PEOPLE, seatFacingRad, seatPosition } from '../contracts';
import type { MotionClip } from '../motion/clip';
import { requireMotion } from './require-motion';

const DRIVEN = [...new Set(layout.joints.flatMap((j) => j.bones))];

export function conversationScene(
  clip: MotionClip,
  colors: number[],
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
  }
  return { scene, animation: new THREE.AnimationClip('conversation', clip.frames / FPS, tracks) };
}

export async function writeGlb(clip: MotionClip, colors: number[]): Promise<ArrayBuffer> {
  const { scene, animation } = conversationScene(clip, colors);
  const out = await new GLTFExporter().parseAsync(scene, { binary: true, animations: [animation] });
  return out as ArrayBuffer;
}
