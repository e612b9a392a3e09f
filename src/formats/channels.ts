/** The 132 motion channels as CSV (a header of channel names, one row per 30 fps frame) or JSON. */
import { allChannelNames, FPS, MOTION_DIM } from '../contracts';
import type { MotionClip } from '../motion/clip';
import { requireMotion } from './require-motion';

export function channelsCsv(clip: MotionClip | null): string {
  const c = requireMotion(clip);
  const out = [`time,${allChannelNames().join(',')}`];
  for (let k = 0; k < c.frames; k++) {
    const row = [(k / FPS).toFixed(4)];
    for (let i = 0; i < MOTION_DIM; i++) row.push(c.data[k * MOTION_DIM + i].toFixed(4));
    out.push(row.join(','));
  }
  return `${out.join('\n')}\n`;
}

export function channelsJson(clip: MotionClip | null, extra: Record<string, unknown> = {}): string {
  const c = requireMotion(clip);
  const frames: number[][] = [];
  for (let k = 0; k < c.frames; k++)
    frames.push(Array.from(c.data.subarray(k * MOTION_DIM, (k + 1) * MOTION_DIM), (v) => Math.round(v * 1e4) / 1e4));
  return JSON.stringify({
    format: 's2m-motion/1',
    fps: FPS,
    units: 'degrees',
    channels: allChannelNames(),
    frames,
    ...extra,
  });
}
