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

/** Build one avatar of the given body colour. */
export function buildAvatar(color: THREE.ColorRepresentation, look: Look = DEFAULT_LOOK): Avatar {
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
  const body = new THREE.Color(color);
  const skin = new THREE.Color(look.skin);
  const hair = new THREE.Color(look.hair);
  const dark = new THREE.Color(0x2a2a35);
  const white = new THREE.Color(0xffffff);
  const w = (n: string) => world.get(n)!;
  const parts: Part[] = [];
  const seg = (bone: string, to: string, r: number, c: THREE.Color) =>
    parts.push({ bone, geometry: capsuleBetween(w(bone), w(to), r), color: c });

  // Torso: pelvis, belly, chest; neck; head with eyes, pupils and a nose (shows facing).
  parts.push({
    bone: 'hips',
    geometry: new THREE.SphereGeometry(0.13, 16, 12).scale(1.1, 0.7, 0.8).translate(0, w('hips').y, 0),
    color: dark,
  });
  seg('spine', 'chest', 0.12, body);
  seg('chest', 'upperChest', 0.135, body);
  parts.push({
    bone: 'upperChest',
    geometry: new THREE.SphereGeometry(0.15, 16, 12).scale(1.25, 0.8, 0.8).translate(0, w('upperChest').y + 0.06, 0),
    color: body,
  });
  seg('neck', 'head', 0.045, skin);
  const hc = w('head')
    .clone()
    .add(new THREE.Vector3(0, 0.09, 0));
  parts.push({
    bone: 'head',
    geometry: new THREE.SphereGeometry(0.1, 24, 18).scale(0.92, 1.1, 1).translate(hc.x, hc.y, hc.z),
    color: skin,
  });
  parts.push({
    bone: 'head',
    geometry: new THREE.ConeGeometry(0.018, 0.045, 10).rotateX(Math.PI / 2).translate(hc.x, hc.y - 0.01, hc.z + 0.105),
    color: skin,
  });
  parts.push({
    bone: 'head',
    geometry: new THREE.SphereGeometry(0.104, 20, 12, 0, Math.PI * 2, 0, Math.PI * 0.42).translate(
      hc.x,
      hc.y + 0.012,
      hc.z - 0.006,
    ),
    color: hair,
  });
  for (const side of ['left', 'right']) {
    const e = w(`${side}Eye`);
    parts.push({
      bone: `${side}Eye`,
      geometry: new THREE.SphereGeometry(0.021, 14, 10).translate(e.x, e.y, e.z),
      color: white,
    });
    parts.push({
      bone: `${side}Eye`,
      geometry: new THREE.SphereGeometry(0.011, 10, 8).translate(e.x, e.y, e.z + 0.016),
      color: dark,
    });
    parts.push({
      bone: 'head',
      geometry: new THREE.BoxGeometry(0.032, 0.006, 0.008)
        .rotateZ(Math.sign(e.x) * 0.12)
        .translate(e.x, e.y + 0.03, e.z + 0.012),
      color: hair,
    });
    seg(`${side}Shoulder`, `${side}UpperArm`, 0.06, body);
    seg(`${side}UpperArm`, `${side}LowerArm`, 0.05, body);
    seg(`${side}LowerArm`, `${side}Hand`, 0.04, skin);
    const h = w(`${side}Hand`);
    const s = side === 'left' ? 1 : -1;
    parts.push(...handParts(`${side}Hand`, h, s, skin));
    seg(`${side}UpperLeg`, `${side}LowerLeg`, 0.07, dark);
    seg(`${side}LowerLeg`, `${side}Foot`, 0.055, dark);
    const f = w(`${side}Foot`);
    parts.push({
      bone: `${side}Foot`,
      geometry: new THREE.BoxGeometry(0.09, 0.06, 0.22).translate(f.x, f.y - 0.02, f.z + 0.05),
      color: dark,
    });
  }

  const order = BONES.map((b) => b.name);
  const geoms = parts.map((p) => {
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
  });
  const geometry = mergeGeometries(geoms)!;
  const material = new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 0.65, metalness: 0.05 });
  const mesh = new THREE.SkinnedMesh(geometry, material);
  mesh.castShadow = true;
  const hips = bones.get('hips')!;
  mesh.add(hips);
  mesh.updateMatrixWorld(true);
  mesh.bind(new THREE.Skeleton(order.map((n) => bones.get(n)!)));
  mesh.frustumCulled = false;
  const head = bones.get('head')!;
  const eye = (side: string) => new THREE.Vector3().subVectors(w(`${side}Eye`), w('head'));
  const face = buildFace([eye('left'), eye('right')], look.skin);
  head.add(face.group);
  const root = new THREE.Group();
  root.add(mesh);
  return { root, mesh, bones, face };
}
