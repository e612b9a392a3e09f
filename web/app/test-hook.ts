/**
 * A small read-only hook on window.__s2m for the browser tests and for
 * embedding developers: the page's state, bone rotations, gaze, motion.
 */

import { BONES } from '../../src/avatar/rig';
import { FPS, MOTION_DIM } from '../../src/contracts';
import { sampleClip } from '../../src/motion/clip';
import { shownMotion } from '../../src/motion/life';
import { flushSave } from './autosave';
import { els } from './dom';
import { client, stage } from './services';
import { state } from './state';
import { timeline } from './timeline-panel';

const round3 = (v: number) => Math.round(v * 1000) / 1000;
type Rotations = [string, number[] | null][];

function snapshot() {
  const { project, audio, recording, clip } = state;
  return {
    model: client.meta?.name ?? null,
    trained: client.meta?.trained ?? null,
    frames: recording?.frames ?? 0,
    motionFrames: clip?.frames ?? 0,
    /** The shown motion's take (a generator with a noise input gives one sample per take). */
    take: project.motion?.take ?? null,
    segments: project.segments.map((s) => ({ ...s })),
    threads: client.threads,
    isolated: globalThis.crossOriginIsolated,
    audio: project.audio?.name ?? null,
    duration: audio?.duration ?? 0,
    loop: project.view.loop,
    speed: project.view.speed,
    camera: project.view.camera,
    cameraPosition: stage.camera.position.toArray().map(round3),
    avatars: stage.avatars.map((a) => a.label),
    saved: els.saveState.textContent,
    view: timeline.view,
    overlaps: timeline.editor.overlaps().length,
    snapping: timeline.snapping,
    busy: state.running !== null || !!state.busy,
    restoring: state.restoring,
    life: { ...stage.lifeToggles },
    /** What the mouths follow: each person's own recording or the one mix. */
    voices: project.voices ? 'own' : 'mix',
    /** Frames the stage has drawn: it draws only while its picture can change. */
    draws: stage.renderer.info.render.frame,
  };
}

export const hook = {
  state: snapshot,
  boneRotations: (p: number): Rotations =>
    BONES.map((b): Rotations[number] => [b.name, stage.avatars[p].bone(b.name)?.quaternion.toArray() ?? null]),
  rawBoneRotations: (p: number): Rotations =>
    BONES.map((b): Rotations[number] => [b.name, stage.avatars[p].rawBone(b.name)?.quaternion.toArray() ?? null]),
  renderAt: (t: number) => stage.render(t),
  /** World-space gaze of p at time t: origin and unit direction. */
  gazeAt: (p: number, t: number) => {
    if (!state.clip) return null;
    const r = stage.gazeRay(p, sampleClip(state.clip, p, t));
    return { origin: r.origin.toArray(), dir: r.dir.toArray() };
  },
  motionAt: (k: number) =>
    state.clip ? Array.from(state.clip.data.subarray(k * MOTION_DIM, (k + 1) * MOTION_DIM)) : null,
  /** Frame k as shown and exported: with the breathing and eye movements the Avatars panel has on. */
  shownMotionAt: (k: number) =>
    state.clip
      ? Array.from(shownMotion(state.clip, state.project.view.life).data.subarray(k * MOTION_DIM, (k + 1) * MOTION_DIM))
      : null,
  /** p's face weights (mouthOpen, aa, ih, ou, ee, oh, blink) as the stage shows them at time t. */
  faceAt: (p: number, t: number) => Array.from(stage.faceWeights(p, t)),
  /** The open recording's speech features, folded to one number (equal features, equal digest). */
  featureDigest: () => {
    const d = state.recording?.features.data;
    let h = 0;
    if (d) for (let i = 0; i < d.length; i++) h = (h * 31 + Math.round(d[i] * 1e4)) % 1_000_000_007;
    return h;
  },
  /** p's mouth opening and blink weight at every frame of the motion, as shown (toggles applied). */
  faceTrack: (p: number) => {
    const n = state.clip?.frames ?? 0;
    const mouth: number[] = [];
    const blink: number[] = [];
    for (let k = 0; k < n; k++) {
      const w = stage.faceWeights(p, (k + 0.5) / FPS);
      mouth.push(round3(w[0]));
      blink.push(round3(w[6]));
    }
    return { mouth, blink };
  },
  flushSave,
  /** The stage itself, for tools (npm run bench:stage hides the faces to measure what they cost). */
  stage,
};

export type S2MHook = typeof hook;
export type S2MState = ReturnType<typeof snapshot>;

export function installTestHook(): void {
  (window as unknown as { __s2m: S2MHook }).__s2m = hook;
}
