/**
 * A procedurally built, skinned avatar whose bones carry VRM humanoid names.
 * Rest pose is the VRM normalised T-pose (identity rotations, +Y up, facing
 * +Z, +X is the character's left), so the 44 motion channels apply directly.
 * Every body part is a primitive rigidly skinned to one bone.
 */
import * as THREE from 'three';
import { mergeGeometries } from 'three/examples/jsm/utils/BufferGeometryUtils.js';
import skeletonJson from '../../contracts/skeleton.json';
import { buildFace, type Face } from './face';

interface BoneSpec {
  name: string;
  parent: string | null;
  offset: [number, number, number]; // from the parent, metres
}

/** The skeleton (contracts/skeleton.json, shared with the BVH exporter): VRM humanoid bone names, T-pose offsets. */
export const BONES = skeletonJson.bones as BoneSpec[];

export interface Avatar {
  root: THREE.Group;
  mesh: THREE.SkinnedMesh;
  bones: Map<string, THREE.Bone>;
  /** Mouth, eyelids and brows on the head bone. */
  face: Face;
}

/** How a built-in character looks besides its clothing colour: skin and hair. */
export interface Look {
  skin: THREE.ColorRepresentation;
  hair: THREE.ColorRepresentation;
}
const DEFAULT_LOOK: Look = { skin: 0xe8c4a0, hair: 0x2a2a35 };

interface Part {
  bone: string;
  geometry: THREE.BufferGeometry;
  color: THREE.Color;
}

function capsuleBetween(a: THREE.Vector3, b: THREE.Vector3, radius: number): THREE.BufferGeometry {
  const dir = new THREE.Vector3().subVectors(b, a);
  const len = Math.max(1e-3, dir.length() - 2 * radius * 0.6);
  const g = new THREE.CapsuleGeometry(radius, len, 6, 12);
  g.applyQuaternion(new THREE.Quaternion().setFromUnitVectors(new THREE.Vector3(0, 1, 0), dir.clone().normalize()));
  g.translate((a.x + b.x) / 2, (a.y + b.y) / 2, (a.z + b.z) / 2);
  return g;
}

/** A palm, four slightly curled fingers and a thumb, rigid on the hand bone (the channels drive no fingers). */
function handParts(bone: string, h: THREE.Vector3, s: number, skin: THREE.Color): Part[] {
  const parts: Part[] = [
    { bone, geometry: new THREE.BoxGeometry(0.07, 0.024, 0.07).translate(h.x + 0.04 * s, h.y, h.z), color: skin },
  ];
  [0.07, 0.078, 0.074, 0.06].forEach((len, i) => {
    const a = new THREE.Vector3(h.x + 0.075 * s, h.y, h.z + 0.026 - i * 0.017);
    const b = a.clone().add(new THREE.Vector3(len * s, -0.012, 0));
    parts.push({ bone, geometry: capsuleBetween(a, b, 0.0075), color: skin });
  });
  const thumb = new THREE.Vector3(h.x + 0.03 * s, h.y - 0.004, h.z + 0.036);
  const tip = thumb.clone().add(new THREE.Vector3(0.035 * s, -0.01, 0.03));
  parts.push({ bone, geometry: capsuleBetween(thumb, tip, 0.009), color: skin });
  return parts;
}

type Positions = (bone: string) => THREE.Vector3;

/** The colours of one avatar. */
interface Palette {
  body: THREE.Color;
  skin: THREE.Color;
  hair: THREE.Color;
  dark: THREE.Color;
  white: THREE.Color;
}

/** The avatar's body colour, the look's skin and hair, and the shared dark and white. */
function paletteOf(color: THREE.ColorRepresentation, look: Look): Palette {
  return {
    body: new THREE.Color(color),
    skin: new THREE.Color(look.skin),
    hair: new THREE.Color(look.hair),
    dark: new THREE.Color(0x2a2a35),
    white: new THREE.Color(0xffffff),
  };
}

/** The skeleton's bones, parented, and each bone's rest position in the avatar's frame. */
function buildBones(): { bones: Map<string, THREE.Bone>; world: Map<string, THREE.Vector3> } {
  const bones = new Map<string, THREE.Bone>();
  const world = new Map<string, THREE.Vector3>();
  for (const spec of BONES) {
    const bone = new THREE.Bone();
    bone.name = spec.name;
    bone.position.set(...spec.offset);
    bones.set(spec.name, bone);
    const base = spec.parent ? world.get(spec.parent)! : new THREE.Vector3();
    world.set(spec.name, base.clone().add(new THREE.Vector3(...spec.offset)));
    if (spec.parent) bones.get(spec.parent)!.add(bone);
  }
  return { bones, world };
}

/** A capsule on `bone` from its rest position to that of `to`. */
function segment(w: Positions, bone: string, to: string, r: number, color: THREE.Color): Part {
  return { bone, geometry: capsuleBetween(w(bone), w(to), r), color };
}

/** Pelvis, belly, chest and neck. */
function torsoParts(w: Positions, c: Palette): Part[] {
  return [
    {
      bone: 'hips',
      geometry: new THREE.SphereGeometry(0.13, 16, 12).scale(1.1, 0.7, 0.8).translate(0, w('hips').y, 0),
      color: c.dark,
    },
    segment(w, 'spine', 'chest', 0.12, c.body),
    segment(w, 'chest', 'upperChest', 0.135, c.body),
    {
      bone: 'upperChest',
      geometry: new THREE.SphereGeometry(0.15, 16, 12).scale(1.25, 0.8, 0.8).translate(0, w('upperChest').y + 0.06, 0),
      color: c.body,
    },
    segment(w, 'neck', 'head', 0.045, c.skin),
  ];
}

/** The head, its nose (shows facing) and its hair. */
function headParts(w: Positions, c: Palette): Part[] {
  const hc = w('head')
    .clone()
    .add(new THREE.Vector3(0, 0.09, 0));
  return [
    {
      bone: 'head',
      geometry: new THREE.SphereGeometry(0.1, 24, 18).scale(0.92, 1.1, 1).translate(hc.x, hc.y, hc.z),
      color: c.skin,
    },
    {
      bone: 'head',
      geometry: new THREE.ConeGeometry(0.018, 0.045, 10)
        .rotateX(Math.PI / 2)
        .translate(hc.x, hc.y - 0.01, hc.z + 0.105),
      color: c.skin,
    },
    {
      bone: 'head',
      geometry: new THREE.SphereGeometry(0.104, 20, 12, 0, Math.PI * 2, 0, Math.PI * 0.42).translate(
        hc.x,
        hc.y + 0.012,
        hc.z - 0.006,
      ),
      color: c.hair,
    },
  ];
}

/** One side's eye, pupil and brow. */
function eyeParts(side: string, w: Positions, c: Palette): Part[] {
  const e = w(`${side}Eye`);
  return [
    {
      bone: `${side}Eye`,
      geometry: new THREE.SphereGeometry(0.021, 14, 10).translate(e.x, e.y, e.z),
      color: c.white,
    },
    {
      bone: `${side}Eye`,
      geometry: new THREE.SphereGeometry(0.011, 10, 8).translate(e.x, e.y, e.z + 0.016),
      color: c.dark,
    },
    {
      bone: 'head',
      geometry: new THREE.BoxGeometry(0.032, 0.006, 0.008)
        .rotateZ(Math.sign(e.x) * 0.12)
        .translate(e.x, e.y + 0.03, e.z + 0.012),
      color: c.hair,
    },
  ];
}

/** One side's arm, hand, leg and foot. */
function limbParts(side: string, w: Positions, c: Palette): Part[] {
  const parts = [
    segment(w, `${side}Shoulder`, `${side}UpperArm`, 0.06, c.body),
    segment(w, `${side}UpperArm`, `${side}LowerArm`, 0.05, c.body),
    segment(w, `${side}LowerArm`, `${side}Hand`, 0.04, c.skin),
  ];
  const h = w(`${side}Hand`);
  const s = side === 'left' ? 1 : -1;
  parts.push(...handParts(`${side}Hand`, h, s, c.skin));
  parts.push(segment(w, `${side}UpperLeg`, `${side}LowerLeg`, 0.07, c.dark));
  parts.push(segment(w, `${side}LowerLeg`, `${side}Foot`, 0.055, c.dark));
  const f = w(`${side}Foot`);
  parts.push({
    bone: `${side}Foot`,
    geometry: new THREE.BoxGeometry(0.09, 0.06, 0.22).translate(f.x, f.y - 0.02, f.z + 0.05),
    color: c.dark,
  });
  return parts;
}

/** Every body part: torso, neck, head with eyes, pupils, brows and a nose, then each side's limbs. */
function bodyParts(w: Positions, c: Palette): Part[] {
  const parts = [...torsoParts(w, c), ...headParts(w, c)];
  for (const side of ['left', 'right']) parts.push(...eyeParts(side, w, c), ...limbParts(side, w, c));
  return parts;
}

/** A part's geometry, non-indexed, rigidly skinned to its bone and vertex-coloured. */
function skinnedPart(p: Part, order: string[]): THREE.BufferGeometry {
  const g = p.geometry.index ? p.geometry.toNonIndexed() : p.geometry;
  g.deleteAttribute('uv');
  const n = g.attributes.position.count;
  const idx = new Uint16Array(n * 4);
  const wgt = new Float32Array(n * 4);
  const col = new Float32Array(n * 3);
  const bi = order.indexOf(p.bone);
  for (let i = 0; i < n; i++) {
    idx[i * 4] = bi;
    wgt[i * 4] = 1;
    col.set([p.color.r, p.color.g, p.color.b], i * 3);
  }
  g.setAttribute('skinIndex', new THREE.Uint16BufferAttribute(idx, 4));
  g.setAttribute('skinWeight', new THREE.Float32BufferAttribute(wgt, 4));
  g.setAttribute('color', new THREE.Float32BufferAttribute(col, 3));
  return g;
}

/** The parts merged into one skinned mesh, bound to the bones. */
function skinnedMesh(parts: Part[], bones: Map<string, THREE.Bone>): THREE.SkinnedMesh {
  const order = BONES.map((b) => b.name);
  const geometry = mergeGeometries(parts.map((p) => skinnedPart(p, order)))!;
  const material = new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 0.65, metalness: 0.05 });
  const mesh = new THREE.SkinnedMesh(geometry, material);
  mesh.castShadow = true;
  const hips = bones.get('hips')!;
  mesh.add(hips);
  mesh.updateMatrixWorld(true);
  mesh.bind(new THREE.Skeleton(order.map((n) => bones.get(n)!)));
  mesh.frustumCulled = false;
  return mesh;
}

/** Build one avatar of the given body colour. */
export function buildAvatar(color: THREE.ColorRepresentation, look: Look = DEFAULT_LOOK): Avatar {
  const { bones, world } = buildBones();
  const w = (n: string) => world.get(n)!;
  const mesh = skinnedMesh(bodyParts(w, paletteOf(color, look)), bones);
  const eye = (side: string) => new THREE.Vector3().subVectors(w(`${side}Eye`), w('head'));
  const face = buildFace([eye('left'), eye('right')], look.skin);
  bones.get('head')!.add(face.group);
  const root = new THREE.Group();
  root.add(mesh);
  return { root, mesh, bones, face };
}
