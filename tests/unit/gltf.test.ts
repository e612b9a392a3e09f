import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { describe, expect, it } from 'vitest';
import { CHANNELS, layout, MOTION_DIM } from '../../src/contracts';
import { writeGlb } from '../../src/formats/gltf';
import { ExportError } from '../../src/formats/require-motion';
import { FACE_DIM } from '../../src/motion/life';
import { jointQuaternion, movingMotion as motion } from './motion-fixture';

// GLTFExporter reads its Blob parts with FileReader, which Node lacks; the browser has it.
if (typeof globalThis.FileReader === 'undefined') {
  class NodeFileReader {
    result: ArrayBuffer | string | null = null;
    onload: (() => void) | null = null;
    onloadend: (() => void) | null = null;
    private done(result: ArrayBuffer | string): void {
      this.result = result;
      this.onload?.();
      this.onloadend?.();
    }
    readAsArrayBuffer(b: Blob) {
      void b.arrayBuffer().then((r) => this.done(r));
    }
    readAsDataURL(b: Blob) {
      void b.arrayBuffer().then((r) => this.done(`data:${b.type};base64,${Buffer.from(r).toString('base64')}`));
    }
  }
  (globalThis as unknown as { FileReader: unknown }).FileReader = NodeFileReader;
}

describe('glTF export', () => {
  it('loads back (three GLTFLoader) with three skinned avatars and one clip whose keys are the channels (≤ 0.5°)', async () => {
    const clip = motion(40);
    const glb = await writeGlb(clip, [0xff0000, 0x00ff00, 0x0000ff]);
    expect(new TextDecoder().decode(new Uint8Array(glb, 0, 4))).toBe('glTF');
    const gltf = await new GLTFLoader().parseAsync(glb, '');
    const skinned: THREE.SkinnedMesh[] = [];
    gltf.scene.traverse((o) => (o as THREE.SkinnedMesh).isSkinnedMesh && skinned.push(o as THREE.SkinnedMesh));
    expect(skinned).toHaveLength(3);
    expect(gltf.animations).toHaveLength(1);
    const anim = gltf.animations[0];
    expect(anim.name).toBe('conversation');
    expect(anim.duration).toBeCloseTo(39 / 30, 5);
    let worst = 0;
    for (let p = 0; p < 3; p++) {
      let off = 0;
      for (const j of layout.joints) {
        for (const b of j.bones) {
          const tr = anim.tracks.find((t) => t.name === `P${p + 1}_${b}.quaternion`)!;
          expect(tr.times).toHaveLength(40);
          for (const k of [0, 13, 39]) {
            const ch = clip.data.subarray(k * MOTION_DIM + p * CHANNELS + off);
            const want = jointQuaternion(j.name, ch);
            worst = Math.max(worst, (new THREE.Quaternion().fromArray(tr.values, 4 * k).angleTo(want) * 180) / Math.PI);
          }
        }
        off += j.axes.length;
      }
    }
    expect(worst).toBeLessThan(0.5);
    // the avatars stand at their seats
    const p2 = gltf.scene.getObjectByName('P2')!;
    expect(p2.position.z).toBeCloseTo(-0.9, 3);
  });

  it('keys the faces: a mouth that opens and eyelids that close where the face weights say', async () => {
    const clip = motion(20);
    const face = new Float32Array(20 * 3 * FACE_DIM);
    face[(10 * 3 + 1) * FACE_DIM] = 1; // P2's mouth wide open at frame 10
    face[(10 * 3 + 1) * FACE_DIM + 1] = 1; // (aa)
    face[(5 * 3 + 2) * FACE_DIM + 6] = 1; // P3's eyes closed at frame 5
    const gltf = await new GLTFLoader().parseAsync(await writeGlb(clip, [0, 0, 0], face), '');
    const track = (name: string) => gltf.animations[0].tracks.find((t) => t.name === name)!;
    const lips = track('P2_face0.scale');
    expect(lips.values[10 * 3 + 1]).toBeGreaterThan(3 * lips.values[0 * 3 + 1]); // taller at frame 10 than at rest
    const lid = track('P3_face2.quaternion');
    const at = (k: number) => new THREE.Quaternion().fromArray(lid.values, 4 * k);
    expect((at(5).angleTo(at(0)) * 180) / Math.PI).toBeGreaterThan(45); // the lid swung down over the eye
    expect(track('P1_face0.scale').values.every((v, i, a) => v === a[i % 3])).toBe(true); // P1 never moved
  });

  it('refuses an empty motion', async () => {
    await expect(writeGlb({ frames: 0, data: new Float32Array(0) }, [0, 0, 0])).rejects.toThrow(ExportError);
  });
});
