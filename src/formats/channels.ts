/**
 * The motion channels as CSV (a header of channel names, one row per 30 fps frame) or JSON: the 132 body channels
 * as shown (the generator's output with breathing and saccades added), then the 21 face channels
 * (contracts/life.json: p0.face.mouthOpen … p2.face.blink, weights 0–1) when the motion has a face.
 */
import { allChannelNames, FPS, MOTION_DIM } from '../contracts';
import type { MotionClip } from '../motion/clip';
import { ALL_ON, FACE_DIM, faceChannelNames, type LifeToggles, shownMotion } from '../motion/life';
import { requireMotion } from './require-motion';

const FACE_ROW = 3 * FACE_DIM;

export function channelsCsv(clip: MotionClip | null, on: LifeToggles = ALL_ON): string {
  const c = requireMotion(clip);
  const { data, face } = shownMotion(c, on);
  const names = [...allChannelNames(), ...(face ? faceChannelNames() : [])];
  const out = [`time,${names.join(',')}`];
  for (let k = 0; k < c.frames; k++) {
    const row = [(k / FPS).toFixed(4)];
    for (let i = 0; i < MOTION_DIM; i++) row.push(data[k * MOTION_DIM + i].toFixed(4));
    if (face) for (let i = 0; i < FACE_ROW; i++) row.push(face[k * FACE_ROW + i].toFixed(4));
    out.push(row.join(','));
  }
  return `${out.join('\n')}\n`;
}

export function channelsJson(
  clip: MotionClip | null,
  extra: Record<string, unknown> = {},
  on: LifeToggles = ALL_ON,
): string {
  const c = requireMotion(clip);
  const { data, face } = shownMotion(c, on);
  const r4 = (v: number) => Math.round(v * 1e4) / 1e4;
  const frames: number[][] = [];
  const faces: number[][] = [];
  for (let k = 0; k < c.frames; k++) {
    frames.push(Array.from(data.subarray(k * MOTION_DIM, (k + 1) * MOTION_DIM), r4));
    if (face) faces.push(Array.from(face.subarray(k * FACE_ROW, (k + 1) * FACE_ROW), r4));
  }
  return JSON.stringify({
    format: 's2m-motion/1',
    fps: FPS,
    units: 'degrees',
    channels: allChannelNames(),
    frames,
    ...(face ? { faceChannels: faceChannelNames(), faceUnits: 'weights 0-1', face: faces } : {}),
    ...extra,
  });
}
