/** The TypeScript side computes the shared contracts exactly as the Python side wrote them (tests/vectors/contracts.json). */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import {
  allChannelNames,
  CHANNELS,
  jointOffset,
  layout,
  MOTION_DIM,
  SPEECH_DIM,
  seatPosition,
} from '../../src/contracts';
import { frameCentre, frameCount } from '../../src/features/framing';
import { planWindows } from '../../src/inference/windows';
import { validateMeta } from '../../src/model/meta';
import { rasterizeMarking } from '../../src/motion/marking';
import { bundledModel } from './bundled';

const vec = JSON.parse(readFileSync('tests/vectors/contracts.json', 'utf8'));

describe('contracts agree between TypeScript and Python', () => {
  it('channel names in order', () => {
    expect(allChannelNames()).toEqual(vec.channelNames);
    expect(MOTION_DIM).toBe(132);
    expect(CHANNELS).toBe(44);
    expect(SPEECH_DIM).toBe(33);
    expect(jointOffset('leftUpperArm')).toBe(layout.armChannels.start);
  });
  it('seat geometry', () => {
    vec.seats.forEach((s: number[], p: number) => {
      seatPosition(p).forEach((v, i) => {
        expect(v).toBeCloseTo(s[i], 12);
      });
    });
  });
  it('window plans (planWindows and post.plan_windows), zero frames refused by both', () => {
    for (const c of vec.windowPlans as { frames: number; window: number; hop: number; starts?: number[] }[]) {
      if (c.starts) expect(planWindows(c.frames, c.window, c.hop)).toEqual(c.starts);
      else expect(() => planWindows(c.frames, c.window, c.hop)).toThrow(/no frames/);
    }
  });
  it('frame counts and centres', () => {
    for (const [n, sr, f] of vec.frameCounts) expect(frameCount(n, sr)).toBe(f);
    vec.frameCentres16k.forEach((c: number, k: number) => {
      expect(frameCentre(k, 16000)).toBe(c);
    });
  });
  it('marking rasterisation', () => {
    const segs = vec.marking.segments.map(([start, end, who]: number[]) => ({ start, end, who }));
    const m = rasterizeMarking(segs, vec.marking.frames);
    expect(Array.from(m)).toEqual(vec.marking.flags.flat());
  });
  it('the bundled model metadata validates and carries this feature configuration', () => {
    const meta = validateMeta(JSON.parse(readFileSync(bundledModel().json, 'utf8')));
    expect(meta.features).toEqual(JSON.parse(readFileSync('contracts/features.json', 'utf8')));
    expect(meta.io.windowFrames - meta.io.inferenceHop).toBe(meta.post.overlap);
  });
});
