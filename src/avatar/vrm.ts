/**
 * Bring your own avatar: a VRM file (0.x or 1.0) loaded with @pixiv/three-vrm
 * and driven by the same driver as the built-in avatar, through the VRM's
 * normalised humanoid bones (VRM 1.0 bone names, T-pose rest, facing +Z).
 * VRM 0.x models are turned to face +Z (`VRMUtils.rotateVRM0`) and their
 * rotations mirrored (x, z negated); gaze goes to the VRM's lookAt when it has one.
 */

import { type VRM, VRMLoaderPlugin, VRMUtils } from '@pixiv/three-vrm';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { life } from '../motion/life';
import type { StageAvatar } from './avatar';
import { applyPose } from './driver';

/** Bones the motion needs and every VRM must have (VRM 1.0 humanoid spec, required set ∩ our channels). */
export const REQUIRED_BONES = [
  'hips',
  'spine',
  'head',
  'leftUpperArm',
  'leftLowerArm',
  'leftHand',
  'rightUpperArm',
  'rightLowerArm',
  'rightHand',
] as const;

/** The VRM expressions the face drives: contracts/life.json's face channels after mouthOpen, named as VRM 1.0 names
 * them (VRM 0.x's a/i/u/e/o map to these). */
export const FACE_EXPRESSIONS = life.faceChannels.slice(1);

export class AvatarError extends Error {
  override name = 'AvatarError';
}

/** The VRM in a glTF file; refuses, in the user's words, a file that is not one or lacks the humanoid's bones. */
async function parseVrm(bytes: ArrayBuffer, fileName: string): Promise<VRM> {
  const loader = new GLTFLoader();
  loader.register((parser) => new VRMLoaderPlugin(parser));
  let vrm: VRM | undefined;
  try {
    const gltf = await loader.parseAsync(bytes, '');
    vrm = gltf.userData.vrm as VRM | undefined;
  } catch (e) {
    const missing = /required but not exist: (.*)$/.exec((e as Error).message ?? '');
    if (missing)
      throw new AvatarError(
        `${fileName} is missing humanoid bones every VRM must have: ${missing[1]}. Assign them in the VRM's humanoid settings; the avatar on this seat is unchanged.`,
      );
    console.warn(`${fileName}: the glTF/VRM parser said:`, e); // for developers; the page says it in the user's words
    throw new AvatarError(
      `${fileName} could not be read as a VRM avatar: it is damaged or not a glTF/VRM file. Choose a .vrm file (VRM 0.x or 1.0, e.g. exported from VRoid Studio); the avatar on this seat is unchanged.`,
    );
  }
  if (!vrm)
    throw new AvatarError(
      `${fileName} is a glTF file but not a VRM (it has no VRM humanoid). Convert it to VRM (e.g. with the UniVRM or VRM Add-on for Blender); the avatar on this seat is unchanged.`,
    );
  return vrm;
}

/** Refuses a VRM without every bone the motion drives. */
function checkBones(vrm: VRM, fileName: string): void {
  const missing = REQUIRED_BONES.filter((b) => !vrm.humanoid.getNormalizedBoneNode(b));
  if (missing.length)
    throw new AvatarError(
      `${fileName} is missing humanoid bones the motion drives: ${missing.join(', ')}. Assign them in the VRM's humanoid settings; the avatar on this seat is unchanged.`,
    );
}

/** Readies the VRM's scene for the stage (facing +Z, shadows, never culled, gaze driven here); returns its root. */
function stageRoot(vrm: VRM, v0: boolean): THREE.Group {
  if (v0) VRMUtils.rotateVRM0(vrm);
  VRMUtils.removeUnnecessaryVertices(vrm.scene);
  vrm.scene.traverse((o) => {
    if ((o as THREE.Mesh).isMesh) {
      o.castShadow = true;
      o.frustumCulled = false;
    }
  });
  if (vrm.lookAt) vrm.lookAt.target = null;
  const root = new THREE.Group();
  root.add(vrm.scene);
  return root;
}

/** The face of the avatar: the FACE_EXPRESSIONS the VRM has, set and read; those it lacks. */
function vrmFace(vrm: VRM): Pick<StageAvatar, 'face' | 'missingExpressions' | 'expressionWeights'> {
  const expr = vrm.expressionManager;
  const has = FACE_EXPRESSIONS.map((n) => !!expr?.getExpression(n));
  const noExpr = FACE_EXPRESSIONS.filter((_, i) => !has[i]);
  return {
    face: (w) => {
      for (let i = 0; i < FACE_EXPRESSIONS.length; i++) if (has[i]) expr!.setValue(FACE_EXPRESSIONS[i], w[i + 1]);
    },
    missingExpressions: noExpr,
    expressionWeights: () =>
      Object.fromEntries(FACE_EXPRESSIONS.filter((_, i) => has[i]).map((n) => [n, expr!.getValue(n) ?? 0])),
  };
}

/** Gaze set on the VRM's lookAt, when it has one. */
function vrmGaze(vrm: VRM): ((yaw: number, pitch: number) => void) | undefined {
  const lookAt = vrm.lookAt;
  return lookAt
    ? (yaw, pitch) => {
        lookAt.yaw = yaw;
        lookAt.pitch = pitch;
      }
    : undefined;
}

/** Loads a VRM file as a stage avatar; an AvatarError says what is wrong with a file that cannot be one. */
export async function loadVrmAvatar(bytes: ArrayBuffer, fileName: string): Promise<StageAvatar> {
  const vrm = await parseVrm(bytes, fileName);
  checkBones(vrm, fileName);
  const v0 = vrm.meta?.metaVersion === '0';
  const root = stageRoot(vrm, v0);
  const lookup = (n: string) =>
    vrm.humanoid.getNormalizedBoneNode(n as Parameters<VRM['humanoid']['getNormalizedBoneNode']>[0]);
  const title = vrm.meta as { name?: string; title?: string } | undefined;
  const { face, missingExpressions, expressionWeights } = vrmFace(vrm);
  const gaze = vrmGaze(vrm);
  return {
    kind: 'vrm',
    label: `${title?.name ?? title?.title ?? 'VRM'} (${fileName}, VRM ${v0 ? '0.x' : '1.0'})`,
    root,
    pose: (ch) => applyPose(lookup, ch, { mirrorZ: v0, gaze }),
    update: (dt) => vrm.update(dt),
    face,
    missingExpressions,
    expressionWeights,
    bone: (n) => lookup(n) ?? null,
    rawBone: (n) => vrm.humanoid.getRawBoneNode(n as Parameters<VRM['humanoid']['getRawBoneNode']>[0]) ?? null,
    dispose: () => VRMUtils.deepDispose(vrm.scene),
  };
}
