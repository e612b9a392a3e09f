/** The stage's controls: size, camera presets and orbit (remembered in the project), the gaze rays. */

import type { LifeToggles } from '../../src/motion/life';
import { CAMERA_PRESETS, type CameraPreset } from '../../src/stage/stage';
import { persist } from './autosave';
import { $, els } from './dom';
import { stage } from './services';
import { state } from './state';
import { timeline } from './timeline-panel';

export function resize(): void {
  const r = els.stage.getBoundingClientRect();
  stage.resize(Math.max(320, Math.round(r.width)), Math.max(180, Math.round(r.height)));
  const tl = els.timeline;
  tl.width = Math.max(600, Math.round(tl.getBoundingClientRect().width));
  timeline.draw();
}

export function setCamera(c: CameraPreset): void {
  stage.setCamera(c);
  state.project.view.camera = c;
  state.project.view.orbit = null;
  for (const b of document.querySelectorAll<HTMLButtonElement>('.cams button'))
    b.setAttribute('aria-pressed', String(b.dataset.cam === c));
  persist('doc');
}

/** The saved camera: a preset, then the orbit the user left it at (if any). */
export function restoreCamera(camera: string, orbit: typeof state.project.view.orbit): void {
  setCamera((CAMERA_PRESETS as readonly string[]).includes(camera) ? (camera as CameraPreset) : 'overview');
  if (!orbit) return;
  stage.camera.position.fromArray(orbit.position);
  stage.controls.target.fromArray(orbit.target);
  stage.controls.update();
  state.project.view.orbit = orbit;
}

export function setGaze(on: boolean): void {
  stage.showGaze = on;
  state.project.view.gaze = on;
  $<HTMLInputElement>('show-gaze').checked = on;
  persist('doc');
}

const LIFE = ['mouths', 'blinks', 'breathing'] as const;

/** Show or hide mouths, blinks or breathing (remembered in the project). */
export function setLife(t: LifeToggles): void {
  stage.setLifeToggles(t);
  state.project.view.life = { ...t };
  for (const k of LIFE) $<HTMLInputElement>(`life-${k}`).checked = t[k];
  persist('doc');
}

export function installStagePanel(): void {
  for (const k of LIFE)
    $<HTMLInputElement>(`life-${k}`).addEventListener('change', (e) =>
      setLife({ ...state.project.view.life, [k]: (e.target as HTMLInputElement).checked }),
    );
  window.addEventListener('resize', resize);
  stage.controls.addEventListener('end', () => {
    state.project.view.orbit = {
      position: stage.camera.position.toArray() as [number, number, number],
      target: stage.controls.target.toArray() as [number, number, number],
    };
    persist('doc');
  });
  for (const b of document.querySelectorAll<HTMLButtonElement>('.cams button'))
    b.addEventListener('click', () => setCamera(b.dataset.cam as CameraPreset));
  $<HTMLInputElement>('show-gaze').addEventListener('change', (e) => setGaze((e.target as HTMLInputElement).checked));
}
