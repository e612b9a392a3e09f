/**
 * The built-in avatar's face parts that move: a mouth shaped by the five vowels and upper eyelids that blink
 * (the brows are part of the body mesh). Rigid meshes on the head bone (the skinned body keeps its one-bone-per-part rule); positions are in the
 * head bone's frame, which is the T-pose world frame moved to the head.
 */
import * as THREE from 'three';

/** Face weights in contracts/life.json order: mouthOpen, aa, ih, ou, ee, oh, blink. */
export type FaceWeights = ArrayLike<number>;

export interface Face {
  group: THREE.Group;
  /** The nodes `set` moves (lips and opening by scale, lids by rotation): what an animation export keys. */
  moving: THREE.Object3D[];
  set(w: FaceWeights): void;
  dispose(): void;
}

const MOUTH = { y: 0.034, z: 0.084, width: 0.026, lips: 0.007, open: 0.022 };
/** The lid's rest rotation (its edge just above the pupil) and its travel to closed, radians. */
const LID_REST = -0.4;
const LID_CLOSE = 1.35;

export function buildFace(eyes: THREE.Vector3[], skin: THREE.ColorRepresentation): Face {
  const group = new THREE.Group();
  group.name = 'face';
  const lipMat = new THREE.MeshStandardMaterial({ color: 0xa8505a, roughness: 0.55 });
  const innerMat = new THREE.MeshStandardMaterial({ color: 0x2a0c10, roughness: 0.9 });
  const lidMat = new THREE.MeshStandardMaterial({ color: skin, roughness: 0.7 });
  const mouthGeom = new THREE.SphereGeometry(1, 20, 10);
  const lips = new THREE.Mesh(mouthGeom, lipMat);
  lips.position.set(0, MOUTH.y, MOUTH.z);
  const inner = new THREE.Mesh(mouthGeom, innerMat); // the opening, just in front of the lips
  inner.position.set(0, MOUTH.y, MOUTH.z + 0.005);
  group.add(lips, inner);
  const lidGeom = new THREE.SphereGeometry(0.0232, 16, 8, 0, Math.PI * 2, 0, Math.PI * 0.5);
  const lids = eyes.map((e) => {
    const lid = new THREE.Mesh(lidGeom, lidMat);
    lid.position.copy(e);
    group.add(lid);
    return lid;
  });
  const set = (w: FaceWeights) => {
    const open = w[0];
    const spread = w[2] + w[4];
    const round = w[3] + w[5];
    const width = MOUTH.width * (1 + 0.3 * spread - 0.3 * round);
    lips.scale.set(width * 1.12, MOUTH.lips + MOUTH.open * open, 0.008);
    inner.scale.set(width * 0.92, Math.max(1e-4, MOUTH.open * open * 0.85), 0.007);
    for (const lid of lids) lid.rotation.x = LID_REST + LID_CLOSE * w[6];
  };
  set([0, 0, 0, 0, 0, 0, 0]);
  return {
    group,
    moving: [lips, inner, ...lids],
    set,
    dispose: () => {
      for (const g of [mouthGeom, lidGeom]) g.dispose();
      for (const m of [lipMat, innerMat, lidMat]) m.dispose();
    },
  };
}
