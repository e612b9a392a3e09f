/**
 * One interlocutor's motion as BVH on the avatar skeleton (contracts/skeleton.json),
 * the TypeScript twin of export/s2m/data/bvh/writer.py `write_bvh`: centimetres, +Y up,
 * facing +Z, every joint 'Yrotation Xrotation Zrotation' (BVH composes listed
 * rotations left to right, R = Ry·Rx·Rz = three.js Euler 'YXZ', so the layout's
 * degrees are written unchanged). Blender: File ▸ Import ▸ Motion Capture (.bvh),
 * scale 0.01 for metres.
 *
 * `atSeat` (the app's default) places the root at the interlocutor's seat and
 * turns it to face the centre, as on the stage, so the three files imported
 * together stand in the conversation: root position = seat + hip height, root
 * Yrotation = hips yaw + seat facing (Ry(θ)·Ry(y)·Rx·Rz = Ry(θ + y)·Rx·Rz).
 * Without it every root is at the origin facing +Z and all channels are the
 * layout's own values (what export/s2m/data/bvh/ writes and reads).
 */

import skeletonJson from '../../contracts/skeleton.json';
import { CHANNELS, FPS, layout, MOTION_DIM, seatFacingDeg, seatPosition } from '../contracts';
import type { MotionClip } from '../motion/clip';
import { requireMotion } from './require-motion';

interface BoneSpec {
  name: string;
  parent: string | null;
  offset: [number, number, number];
}
const BONES = skeletonJson.bones as BoneSpec[];

/** Channel index (within one interlocutor's 44) of each bone's x/y/z, or gaze yaw/pitch for the eyes. */
function boneChannels(): Map<string, { kind: 'xyz' | 'gaze'; at: number }> {
  const m = new Map<string, { kind: 'xyz' | 'gaze'; at: number }>();
  let off = 0;
  for (const j of layout.joints) {
    for (const b of j.bones) m.set(b, { kind: j.name === 'gaze' ? 'gaze' : 'xyz', at: off });
    off += j.axes.length;
  }
  return m;
}

const f4 = (v: number) => (Math.abs(v) < 5e-5 ? '0.0000' : v.toFixed(4));

export function writeBvh(clip: MotionClip, person: number, opts: { atSeat?: boolean } = {}): string {
  requireMotion(clip);
  const children = new Map<string | null, BoneSpec[]>();
  for (const b of BONES) children.set(b.parent, [...(children.get(b.parent) ?? []), b]);
  const lines = ['HIERARCHY'];
  const order: BoneSpec[] = [];
  const emit = (b: BoneSpec, depth: number) => {
    const pad = '  '.repeat(depth);
    lines.push(`${pad}${b.parent === null ? 'ROOT' : 'JOINT'} ${b.name}`, `${pad}{`);
    // The root's OFFSET is 0 and its position channels absolute (as in CMU/Mixamo files): readers disagree on adding the two.
    lines.push(
      `${pad}  OFFSET ${b.parent === null ? '0.0000 0.0000 0.0000' : b.offset.map((v) => f4(100 * v)).join(' ')}`,
    );
    lines.push(
      `${pad}  CHANNELS ${b.parent === null ? '6 Xposition Yposition Zposition' : '3'} Yrotation Xrotation Zrotation`,
    );
    order.push(b);
    const kids = children.get(b.name) ?? [];
    for (const c of kids) emit(c, depth + 1);
    if (kids.length === 0)
      lines.push(
        `${pad}  End Site`,
        `${pad}  {`,
        `${pad}    OFFSET 0.0000 ${b.name.endsWith('Foot') ? '-' : ''}5.0000 0.0000`,
        `${pad}  }`,
      );
    lines.push(`${pad}}`);
  };
  emit(children.get(null)![0], 0);
  const map = boneChannels();
  lines.push('MOTION', `Frames: ${clip.frames}`, `Frame Time: ${(1 / FPS).toFixed(8)}`);
  const seat = opts.atSeat ? seatPosition(person) : [0, 0, 0];
  const facing = opts.atSeat ? seatFacingDeg(person) : 0;
  const root = BONES[0].offset.map((v, i) => f4(100 * (v + seat[i]))).join(' ');
  const row: string[] = [];
  for (let k = 0; k < clip.frames; k++) {
    const base = k * MOTION_DIM + person * CHANNELS;
    row.length = 0;
    row.push(root);
    for (const b of order) {
      const c = map.get(b.name);
      if (!c) row.push('0.0000 0.0000 0.0000');
      else if (c.kind === 'gaze') row.push(`${f4(clip.data[base + c.at])} ${f4(clip.data[base + c.at + 1])} 0.0000`);
      else {
        const yaw = clip.data[base + c.at + 1] + (b.parent === null ? facing : 0);
        row.push(`${f4(yaw)} ${f4(clip.data[base + c.at])} ${f4(clip.data[base + c.at + 2])}`);
      }
    }
    lines.push(row.join(' '));
  }
  return `${lines.join('\n')}\n`;
}
