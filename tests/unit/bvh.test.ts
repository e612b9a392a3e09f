import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import * as THREE from 'three';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import { describe, expect, it } from 'vitest';
import { BONES } from '../../src/avatar/rig';
import { CHANNELS, layout, MOTION_DIM, seatPosition } from '../../src/contracts';
import { writeBvh } from '../../src/formats/bvh';
import { channelsCsv, channelsJson } from '../../src/formats/channels';
import { ExportError } from '../../src/formats/require-motion';
import { life, lifeFromFeatures } from '../../src/motion/life';
import { jointQuaternion, movingMotion as motion } from './motion-fixture';

describe('BVH export', () => {
  it('parses back with three.js BVHLoader to the same rotations (≤ 0.5°)', () => {
    const clip = motion(45);
    for (let p = 0; p < 3; p++) {
      const bvh = new BVHLoader().parse(writeBvh(clip, p));
      expect(bvh.skeleton.bones.map((b) => b.name).filter((n) => !n.startsWith('ENDSITE'))).toEqual(
        expect.arrayContaining(BONES.map((b) => b.name)),
      );
      // BVHLoader's clip: one quaternion track per joint, a key per frame
      const track = (name: string) => bvh.clip.tracks.find((t) => t.name === `${name}.quaternion`)!;
      expect(track('head').times).toHaveLength(45);
      let worst = 0;
      for (const k of [0, 7, 22, 44]) {
        let off = 0;
        for (const j of layout.joints) {
          const ch = clip.data.subarray(
            k * MOTION_DIM + p * CHANNELS + off,
            k * MOTION_DIM + p * CHANNELS + off + j.axes.length,
          );
          const want = jointQuaternion(j.name, ch);
          for (const name of j.bones) {
            const got = new THREE.Quaternion().fromArray(track(name).values, 4 * k);
            worst = Math.max(worst, (got.angleTo(want) * 180) / Math.PI);
          }
          off += j.axes.length;
        }
      }
      expect(worst).toBeLessThan(0.5);
    }
  });

  // An independent reader: the project's Python importer (scipy rotations), which users run on exported BVH to train.
  it.skipIf(!existsSync('.venv/bin/python'))(
    'reads back through the Python BVH importer to the same 44 channels (≤ 0.5°)',
    () => {
      const clip = motion(30);
      const dir = mkdtempSync(join(tmpdir(), 's2m-bvh-'));
      const file = join(dir, 'p2.bvh');
      writeFileSync(file, writeBvh(clip, 1));
      const code =
        'import sys, json\nfrom pathlib import Path\nfrom s2m.data.bvh import read_bvh, to_layout\np = Path(sys.argv[1])\nprint(json.dumps(to_layout(read_bvh(p), p).tolist()))';
      const back = JSON.parse(execFileSync('.venv/bin/python', ['-c', code, file], { encoding: 'utf8' })) as number[][];
      expect(back).toHaveLength(30);
      let worst = 0;
      for (const [k, row] of back.entries())
        for (const [c, v] of row.entries())
          worst = Math.max(worst, Math.abs(v - clip.data[k * MOTION_DIM + CHANNELS + c]));
      expect(worst).toBeLessThan(0.5);
    },
  );

  it('at the seats: roots stand where the stage puts them, turned to the centre, the rest unchanged', () => {
    const clip = motion(10);
    for (let p = 0; p < 3; p++) {
      const plain = new BVHLoader().parse(writeBvh(clip, p)).clip.tracks;
      const placed = new BVHLoader().parse(writeBvh(clip, p, { atSeat: true })).clip.tracks;
      const pos = placed.find((t) => t.name === 'hips.position')!.values;
      const [x, , z] = seatPosition(p);
      expect([pos[0], pos[1], pos[2]].map((v) => Math.round(v * 100) / 100)).toEqual([
        Math.round(x * 1e4) / 100,
        95,
        Math.round(z * 1e4) / 100,
      ]);
      const facing = new THREE.Quaternion().setFromAxisAngle(
        new THREE.Vector3(0, 1, 0),
        ((layout.seats.azimuthDeg[p] + 180) * Math.PI) / 180,
      );
      for (const k of [0, 9]) {
        const want = facing
          .clone()
          .multiply(new THREE.Quaternion().fromArray(plain.find((t) => t.name === 'hips.quaternion')!.values, 4 * k));
        const got = new THREE.Quaternion().fromArray(placed.find((t) => t.name === 'hips.quaternion')!.values, 4 * k);
        expect((got.angleTo(want) * 180) / Math.PI).toBeLessThan(0.1); // float32 tracks: acos near 1 resolves ~0.03°
      }
      const head = (tr: THREE.KeyframeTrack[]) => Array.from(tr.find((t) => t.name === 'head.quaternion')!.values);
      expect(head(placed)).toEqual(head(plain));
    }
  });

  it('writes the skeleton in centimetres with 6 root channels and 3 per joint', () => {
    const text = writeBvh(motion(3), 0);
    expect(text).toMatch(
      /^HIERARCHY\nROOT hips\n\{\n {2}OFFSET 0.0000 0.0000 0.0000\n {2}CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation/,
    );
    expect(text).toMatch(/Frames: 3\nFrame Time: 0.03333333\n/);
    const rows = text.trim().split('\n').slice(-3);
    expect(rows.every((r) => r.split(' ').length === 3 + 3 * BONES.length)).toBe(true);
  });

  it('refuses an empty motion with what to do', () => {
    expect(() => writeBvh({ frames: 0, data: new Float32Array(0) }, 0)).toThrow(ExportError);
    expect(() => writeBvh({ frames: 0, data: new Float32Array(0) }, 0)).toThrow(/generate motion first/);
    expect(() => channelsCsv(null)).toThrow(/generate motion first/);
  });

  it('CSV and JSON carry every channel of every frame', () => {
    const clip = motion(4);
    const csv = channelsCsv(clip).trim().split('\n');
    expect(csv).toHaveLength(5);
    expect(csv[0].split(',')).toHaveLength(1 + MOTION_DIM);
    expect(csv[0].startsWith('time,p0.gaze.yaw,p0.gaze.pitch,p0.head.x')).toBe(true);
    expect(Number(csv[2].split(',')[5])).toBeCloseTo(clip.data[MOTION_DIM + 4], 3);
    const j = JSON.parse(channelsJson(clip, { model: 'm' }));
    expect(j.frames).toHaveLength(4);
    expect(j.frames[3][131]).toBeCloseTo(clip.data[3 * MOTION_DIM + 131], 3);
    expect(j.model).toBe('m');
  });

  it('with a face: the body as shown (breathing added) and 21 face channels; toggles off zero them', () => {
    const clip = motion(60);
    const marking = new Float32Array(60 * 3).map((_, i) => (i % 3 === 1 ? 1 : 0));
    const feats = new Float32Array(60 * 33).map((_, i) => (i % 33 === 1 ? (Math.floor(i / 33) % 8 < 4 ? 150 : 0) : 0));
    clip.life = lifeFromFeatures(feats, marking, clip.data, 60);
    const csv = channelsCsv(clip).trim().split('\n');
    const head = csv[0].split(',');
    expect(head).toHaveLength(1 + MOTION_DIM + 21);
    expect(head.slice(-7)).toEqual(life.faceChannels.map((c) => `p2.face.${c}`));
    const col = head.indexOf('p1.face.mouthOpen');
    const opens = csv.slice(1).map((r) => Number(r.split(',')[col]));
    expect(Math.max(...opens)).toBeGreaterThan(0.5);
    const chest = head.indexOf('p0.chest.x');
    const breathed = csv.slice(1).map((r, k) => Number(r.split(',')[chest]) - clip.data[k * MOTION_DIM + chest - 1]);
    expect(Math.min(...breathed)).toBeLessThan(-0.3); // the chest extends on each inhale
    const off = channelsCsv(clip, { mouths: false, blinks: true, breathing: false }).trim().split('\n');
    expect(off.slice(1).every((r) => Number(r.split(',')[col]) === 0)).toBe(true);
    expect(Number(off[20].split(',')[chest])).toBeCloseTo(clip.data[19 * MOTION_DIM + chest - 1], 3);
    const j = JSON.parse(channelsJson(clip));
    expect(j.faceChannels).toHaveLength(21);
    expect(j.face).toHaveLength(60);
  });
});
