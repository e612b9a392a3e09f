/**
 * VRM files built by the tests: the avatar skeleton (contracts/skeleton.json)
 * as glTF nodes with a VRM 1.0 (VRMC_vrm) or VRM 0.x (VRM) humanoid, written
 * as GLB. No meshes: the tests look at the bones.
 */
import skeleton from '../../contracts/skeleton.json';

export function buildVrm(version: '1.0' | '0.x', opts: { drop?: string[] } = {}): Buffer {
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
  const json: Record<string, unknown> = { asset: { version: '2.0', generator: 's2m-net-web tests' }, scene: 0, scenes: [{ nodes: [0] }], nodes };
  if (version === '1.0') {
    json.extensionsUsed = ['VRMC_vrm'];
    json.extensions = {
      VRMC_vrm: {
        specVersion: '1.0',
        meta: { name: 'Test VRM 1.0', version: '1', authors: ['s2m-net-web tests'], licenseUrl: 'https://vrm.dev/licenses/1.0/' },
        humanoid: { humanBones: Object.fromEntries(kept.map((b) => [b.name, { node: index.get(b.name) }])) },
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
  let text = Buffer.from(JSON.stringify(json));
  if (text.length % 4) text = Buffer.concat([text, Buffer.alloc(4 - (text.length % 4), 0x20)]);
  const head = Buffer.alloc(20);
  head.write('glTF', 0);
  head.writeUInt32LE(2, 4);
  head.writeUInt32LE(20 + text.length, 8);
  head.writeUInt32LE(text.length, 12);
  head.writeUInt32LE(0x4e4f534a, 16); // 'JSON'
  return Buffer.concat([head, text]);
}
