/**
 * VRM files built by the tests: the avatar skeleton (contracts/skeleton.json)
 * as glTF nodes with a VRM 1.0 (VRMC_vrm) or VRM 0.x (VRM) humanoid, written
 * as GLB. With `mesh`, a skinned mesh (a box on every bone, rigidly weighted,
 * inverse bind matrices from the rest pose) so that the VRM is drawn.
 */
import skeleton from '../../contracts/skeleton.json';

/** The parts of a glTF document this fixture writes (the rest of the keys are free-form). */
interface Gltf extends Record<string, unknown> {
  nodes: Record<string, unknown>[];
  scenes: { nodes: number[] }[];
}

export function buildVrm(
  version: '1.0' | '0.x',
  opts: { drop?: string[]; mesh?: boolean; expressions?: string[] } = {},
): Buffer {
  const bones = skeleton.bones;
  const index = new Map(bones.map((b, i) => [b.name, i]));
  const nodes = bones.map((b) => ({
    name: b.name,
    // VRM 0.x models face −Z: mirror x and z of the T-pose offsets
    translation: version === '1.0' ? b.offset : [-b.offset[0], b.offset[1], -b.offset[2]],
    children: bones.filter((c) => c.parent === b.name).map((c) => index.get(c.name)!),
  }));
  for (const n of nodes) if (n.children.length === 0) delete (n as { children?: number[] }).children;
  const kept = bones.filter((b) => !opts.drop?.includes(b.name));
  const json: Gltf = {
    asset: { version: '2.0', generator: 's2m-net-web tests' },
    scene: 0,
    scenes: [{ nodes: [0] }],
    nodes,
  };
  if (version === '1.0') {
    json.extensionsUsed = ['VRMC_vrm'];
    json.extensions = {
      VRMC_vrm: {
        specVersion: '1.0',
        meta: {
          name: 'Test VRM 1.0',
          version: '1',
          authors: ['s2m-net-web tests'],
          licenseUrl: 'https://vrm.dev/licenses/1.0/',
        },
        humanoid: { humanBones: Object.fromEntries(kept.map((b) => [b.name, { node: index.get(b.name) }])) },
        // preset expressions without binds: three-vrm registers them, so the face drives them by name
        ...(opts.expressions
          ? { expressions: { preset: Object.fromEntries(opts.expressions.map((n) => [n, {}])) } }
          : {}),
      },
    };
  } else {
    json.extensionsUsed = ['VRM'];
    json.extensions = {
      VRM: {
        specVersion: '0.0',
        meta: { title: 'Test VRM 0.x', version: '1', author: 's2m-net-web tests' },
        humanoid: { humanBones: kept.map((b) => ({ bone: b.name, node: index.get(b.name), useDefaultValues: true })) },
      },
    };
  }
  const bin = opts.mesh
    ? addSkinnedMesh(
        json,
        nodes.map((n) => n.translation as number[]),
        bones.map((b) => (b.parent ? index.get(b.parent)! : -1)),
      )
    : null;
  let text = Buffer.from(JSON.stringify(json));
  if (text.length % 4) text = Buffer.concat([text, Buffer.alloc(4 - (text.length % 4), 0x20)]);
  const chunks = [chunk(text, 0x4e4f534a)]; // 'JSON'
  if (bin) chunks.push(chunk(bin, 0x004e4942)); // 'BIN\0'
  const head = Buffer.alloc(12);
  head.write('glTF', 0);
  head.writeUInt32LE(2, 4);
  head.writeUInt32LE(12 + chunks.reduce((n, c) => n + c.length, 0), 8);
  return Buffer.concat([head, ...chunks]);
}

function chunk(data: Buffer, type: number): Buffer {
  const h = Buffer.alloc(8);
  h.writeUInt32LE(data.length, 0);
  h.writeUInt32LE(type, 4);
  return Buffer.concat([h, data]);
}

/** A 6 cm box at every joint, skinned to it; adds buffers, accessors, mesh, skin and a node to `json`, returns the BIN chunk. */
function addSkinnedMesh(json: Gltf, local: number[][], parent: number[]): Buffer {
  const world = local.map(() => [0, 0, 0]);
  for (const [i, t] of local.entries()) world[i] = parent[i] < 0 ? [...t] : world[parent[i]].map((v, k) => v + t[k]);
  const n = local.length;
  const pos = new Float32Array(n * 8 * 3);
  const joints = new Uint16Array(n * 8 * 4);
  const weights = new Float32Array(n * 8 * 4);
  const idx = new Uint16Array(n * 36);
  const faces = [
    0, 1, 3, 0, 3, 2, 4, 6, 7, 4, 7, 5, 0, 4, 5, 0, 5, 1, 2, 3, 7, 2, 7, 6, 0, 2, 6, 0, 6, 4, 1, 5, 7, 1, 7, 3,
  ];
  for (let b = 0; b < n; b++) {
    for (let v = 0; v < 8; v++) {
      const o = b * 8 + v;
      pos.set(
        [
          world[b][0] + (v & 4 ? 0.03 : -0.03),
          world[b][1] + (v & 2 ? 0.03 : -0.03),
          world[b][2] + (v & 1 ? 0.03 : -0.03),
        ],
        o * 3,
      );
      joints[o * 4] = b;
      weights[o * 4] = 1;
    }
    for (const [k, f] of faces.entries()) idx[b * 36 + k] = b * 8 + f;
  }
  const ibm = new Float32Array(n * 16);
  for (const [b, w] of world.entries()) ibm.set([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -w[0], -w[1], -w[2], 1], b * 16);
  const parts = [pos, joints, weights, idx, ibm].map((a) => Buffer.from(a.buffer, a.byteOffset, a.byteLength));
  const views: { buffer: number; byteOffset: number; byteLength: number }[] = [];
  let off = 0;
  for (const p of parts) {
    views.push({ buffer: 0, byteOffset: off, byteLength: p.length });
    off += p.length + ((4 - (p.length % 4)) % 4);
  }
  const bin = Buffer.concat(parts.flatMap((p) => [p, Buffer.alloc((4 - (p.length % 4)) % 4)]));
  const min = [0, 1, 2].map((k) => Math.min(...Array.from({ length: n * 8 }, (_, i) => pos[i * 3 + k])));
  const max = [0, 1, 2].map((k) => Math.max(...Array.from({ length: n * 8 }, (_, i) => pos[i * 3 + k])));
  json.buffers = [{ byteLength: bin.length }];
  json.bufferViews = views;
  json.accessors = [
    { bufferView: 0, componentType: 5126, count: n * 8, type: 'VEC3', min, max },
    { bufferView: 1, componentType: 5123, count: n * 8, type: 'VEC4' },
    { bufferView: 2, componentType: 5126, count: n * 8, type: 'VEC4' },
    { bufferView: 3, componentType: 5123, count: n * 36, type: 'SCALAR' },
    { bufferView: 4, componentType: 5126, count: n, type: 'MAT4' },
  ];
  json.materials = [
    { pbrMetallicRoughness: { baseColorFactor: [0.2, 0.6, 1, 1], metallicFactor: 0, roughnessFactor: 0.7 } },
  ];
  json.meshes = [{ primitives: [{ attributes: { POSITION: 0, JOINTS_0: 1, WEIGHTS_0: 2 }, indices: 3, material: 0 }] }];
  json.skins = [{ joints: Array.from({ length: n }, (_, i) => i), inverseBindMatrices: 4, skeleton: 0 }];
  json.nodes.push({ name: 'body', mesh: 0, skin: 0 });
  json.scenes[0].nodes.push(json.nodes.length - 1);
  return bin;
}
