import { describe, expect, it } from 'vitest';
import { encodeWav, mixTracks } from '../../src/audio/wav';
import { MOTION_DIM, PEOPLE } from '../../src/contracts';
import { checkTake } from '../../src/inference/recording';
import {
  DEFAULT_VIEW,
  decodeProject,
  emptyProject,
  encodeProject,
  ProjectError,
  readTake,
  readView,
  readVoices,
} from '../../src/project/project';

describe('project files', () => {
  it('round-trip audio, marking, motion, avatars and view', async () => {
    const p = emptyProject();
    p.audio = { name: 'talk.wav', type: 'audio/wav', bytes: encodeWav(new Float32Array([0, 0.5, -0.5, 1]), 16000) };
    p.segments = [{ start: 0.1, end: 0.9, who: 2 }];
    const data = Float32Array.from({ length: 3 * MOTION_DIM }, (_, i) => Math.sin(i));
    p.motion = { frames: 3, data, model: 's2m-small', trained: true, take: 4294967295 };
    p.avatars[1] = { kind: 'vrm', file: { name: 'me.vrm', type: '', bytes: new Uint8Array([7, 8, 9]).buffer } };
    const life = { mouths: false, blinks: true, breathing: false };
    p.view = { camera: 'close2', time: 12.5, speed: 0.5, loop: [1, 2], zoom: 10, scroll: 3, gaze: true, life };
    const back = decodeProject(await encodeProject(p).arrayBuffer());
    expect(back.segments).toEqual(p.segments);
    expect(back.view).toEqual({ ...p.view, orbit: p.view.orbit ?? null });
    expect(Array.from(back.motion!.data)).toEqual(Array.from(data));
    expect(back.motion!.model).toBe('s2m-small');
    expect(back.motion!.take).toBe(4294967295);
    expect(new Uint8Array(back.audio!.bytes)).toEqual(new Uint8Array(p.audio.bytes));
    expect(back.avatars[0]).toEqual({ kind: 'procedural' });
    expect(back.avatars[1].kind === 'vrm' && Array.from(new Uint8Array(back.avatars[1].file.bytes))).toEqual([7, 8, 9]);
    expect(back.voices).toBeNull();
  });

  it('a take is an integer from 0 to 2³² − 1: a saved one that is not reads as 0, a generation refuses it', () => {
    for (const ok of [0, 1, 4294967295]) {
      expect(readTake(ok)).toBe(ok);
      expect(() => checkTake(ok)).not.toThrow();
    }
    for (const bad of [-1, 1.5, 4294967296, Number.NaN, '3', null, undefined]) expect(readTake(bad)).toBe(0);
    for (const bad of [-1, 1.5, 4294967296, Number.NaN])
      expect(() => checkTake(bad)).toThrow(/must be an integer from 0 to 4294967295/);
  });

  it('keep each person’s voice (per-person recordings) and drop a damaged one', async () => {
    const p = emptyProject();
    const f = (k: number) => Float32Array.from({ length: 4 * PEOPLE }, (_, i) => i * k);
    p.voices = { frames: 4, levels: f(1), tilts: f(2), voiced: f(0) };
    const back = decodeProject(await encodeProject(p).arrayBuffer());
    expect(Array.from(back.voices!.tilts)).toEqual(Array.from(p.voices.tilts));
    expect(readVoices({ ...p.voices, frames: 5 })).toBeNull();
    expect(readVoices({ frames: 4, levels: [1, 2] })).toBeNull();
  });

  it('refuses files that are not projects or are cut short, naming the file', async () => {
    expect(() => decodeProject(new TextEncoder().encode('hello world, not a project').buffer, 'x.s2m')).toThrow(
      /x.s2m is not a usable S2M-Net project \(it does not start with S2MPROJ1\)/,
    );
    const p = emptyProject();
    p.audio = { name: 'a.wav', type: 'audio/wav', bytes: new ArrayBuffer(1000) };
    const full = await encodeProject(p).arrayBuffer();
    expect(() => decodeProject(full.slice(0, full.byteLength - 10), 'y.s2m')).toThrow(ProjectError);
    expect(() => decodeProject(full.slice(0, full.byteLength - 10), 'y.s2m')).toThrow(/truncated/);
  });

  it('mixes per-person tracks without clipping', () => {
    const m = mixTracks([new Float32Array([0.8, 0.1]), new Float32Array([0.8, 0.1, 0.3])]);
    expect(m.length).toBe(3);
    expect(Math.max(...m)).toBeCloseTo(1, 6);
    expect(m[2]).toBeCloseTo(0.3 / 1.6, 6);
  });
});

describe('readView: a damaged saved view takes its defaults field by field', () => {
  it('keeps what is valid and replaces what is not', () => {
    const v = readView({
      camera: 'close1',
      speed: Number.NaN,
      time: 3,
      loop: [5, 2],
      zoom: -1,
      orbit: { position: [1, 2, 3], target: [0, 1] } as never,
    });
    expect(v).toEqual({ ...DEFAULT_VIEW, camera: 'close1', time: 3 });
    expect(readView({ speed: '2' as never, gaze: 1 as never, loop: [1, 2] }).loop).toEqual([1, 2]);
    expect(readView(undefined)).toEqual(DEFAULT_VIEW);
    // a project saved before the face toggles, or with a damaged entry, shows everything but what was turned off
    expect(readView({ life: { mouths: false, blinks: 'no' } as never }).life).toEqual({
      mouths: false,
      blinks: true,
      breathing: true,
    });
  });
});
