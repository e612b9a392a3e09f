/** The Export menu: motion (BVH, glTF, channels), video, labels, project, screenshot. Every export says what it wrote. */
import { PEOPLE } from '../../src/contracts';
import { writeBvh } from '../../src/formats/bvh';
import { channelsCsv, channelsJson } from '../../src/formats/channels';
import { requireMotion } from '../../src/formats/require-motion';
import type { MotionClip } from '../../src/motion/clip';
import { shownMotion } from '../../src/motion/life';
import { encodeProject } from '../../src/project/project';
import { PERSON_COLORS } from '../../src/stage/stage';
import { formatAudacity, formatCsv } from '../../src/timeline/labels';
import { download } from '../download';
import { recordWebm } from '../recorder';
import { $, els } from './dom';
import { stage } from './services';
import { state } from './state';
import { clearMessages, errorText, fmtTime, isAbort, say, setProgress } from './status';
import { timeline } from './timeline-panel';

const stem = () => (state.project.audio?.name ?? 's2m').replace(/\.[^.]+$/, '');
const text = (s: string, type: string) => new Blob([s], { type });
const mb = (n: number) => `${(n / 1e6).toFixed(1)} MB`;

function save(blob: Blob, name: string, what: string): void {
  download(blob, name);
  say(`Exported ${name}: ${what}.`);
}

function requireMarking(): void {
  if (state.project.segments.length === 0)
    throw new Error('There is no marking to export yet: mark who speaks (or import labels) first.');
}

/** The motion as shown: breathing and saccades added where the Avatars panel has them on (what every export writes). */
function shownBody(): MotionClip {
  const clip = requireMotion(state.clip);
  return { frames: clip.frames, data: shownMotion(clip, state.project.view.life).data };
}

const exporters: Record<string, () => Promise<void> | void> = {
  bvh: () => {
    const clip = shownBody();
    for (let p = 0; p < PEOPLE; p++)
      download(text(writeBvh(clip, p, { atSeat: true }), 'text/plain'), `${stem()}-P${p + 1}.bvh`);
    say(
      `Exported ${stem()}-P1.bvh … P3.bvh (the body only: BVH has no face; the channels CSV/JSON carry it. Centimetres, Y up, each at its seat facing the others). Blender: File ▸ Import ▸ Motion Capture (.bvh), scale 0.01, tick Update Scene FPS.`,
    );
  },
  glb: async () => {
    const clip = requireMotion(state.clip);
    const shown = shownMotion(clip, state.project.view.life);
    setProgress(-1, 'Writing the glTF scene…');
    const { writeGlb } = await import('../../src/formats/gltf');
    const glb = await writeGlb({ frames: clip.frames, data: shown.data }, PERSON_COLORS, shown.face);
    setProgress(null);
    save(
      new Blob([glb], { type: 'model/gltf-binary' }),
      `${stem()}.glb`,
      `the three built-in avatars at their seats with one animation "conversation", bodies and faces (${mb(glb.byteLength)})`,
    );
  },
  csv: () => {
    const clip = requireMotion(state.clip);
    const on = state.project.view.life;
    const what = `${clip.frames} frames × 132 body channels${clip.life ? ' and 21 face channels' : ''}`;
    save(text(channelsCsv(clip, on), 'text/csv'), `${stem()}-motion.csv`, what);
  },
  json: () => {
    const clip = requireMotion(state.clip);
    const extra = { model: state.project.motion?.model, trained: state.project.motion?.trained };
    const json = channelsJson(clip, extra, state.project.view.life);
    save(text(json, 'application/json'), `${stem()}-motion.json`, `${clip.frames} frames, body and face`);
  },
  labels: () => {
    requireMarking();
    const segs = state.project.segments;
    save(text(formatAudacity(segs), 'text/plain'), `${stem()}-labels.txt`, `${segs.length} segments (Audacity)`);
  },
  'labels-csv': () => {
    requireMarking();
    const segs = state.project.segments;
    save(text(formatCsv(segs), 'text/csv'), `${stem()}-labels.csv`, `${segs.length} segments (CSV)`);
  },
  project: () => {
    state.project.view = { ...state.project.view, time: els.player.currentTime, ...timeline.view };
    const blob = encodeProject(state.project);
    save(
      blob,
      `${stem()}.s2m`,
      `recording, marking, motion, avatars and view (${mb(blob.size)}); Open project reads it`,
    );
  },
  png: async () => {
    const name = `${stem()}-${fmtTime(els.player.currentTime).replace(/[:.]/g, '-')}.png`;
    save(await stage.screenshot(), name, 'the stage as shown');
  },
  webm: () => exportVideo(),
};

async function exportVideo(): Promise<void> {
  const { audio } = state;
  if (!state.clip || !audio)
    throw new Error('There is no motion to record yet: generate motion first (press Generate), then export the video.');
  const [from, to] = state.project.view.loop ?? [0, audio.duration];
  state.busy = new AbortController();
  els.stopJob.hidden = false;
  try {
    const blob = await recordWebm(
      els.stage,
      els.player,
      from,
      to,
      (f) => setProgress(f, `Recording video ${fmtTime(from)}–${fmtTime(to)} in real time… ${Math.round(100 * f)}%`),
      state.busy.signal,
    );
    setProgress(null);
    save(blob, `${stem()}.webm`, `${(to - from).toFixed(1)} s of video (${mb(blob.size)})`);
  } catch (e) {
    setProgress(null, isAbort(e) ? 'Video export stopped.' : '');
    if (!isAbort(e)) throw e;
  } finally {
    state.busy = null;
    els.stopJob.hidden = true;
  }
}

async function exportAs(kind: string): Promise<void> {
  clearMessages();
  try {
    await exporters[kind]?.();
  } catch (e) {
    setProgress(null);
    say(errorText(e), 'error');
  }
}

export function installExportMenu(): void {
  const menu = $('export-menu') as HTMLDetailsElement;
  const close = () => {
    menu.open = false;
    menu.querySelector('summary')?.focus();
  };
  document.addEventListener('keydown', (e) => {
    if (e.key === 'Escape' && menu.open) close();
  });
  document.addEventListener('pointerdown', (e) => {
    if (menu.open && !menu.contains(e.target as Node)) menu.open = false;
  });
  for (const b of menu.querySelectorAll<HTMLButtonElement>('[data-export]'))
    b.addEventListener('click', () => {
      close();
      void exportAs(b.dataset.export ?? '');
    });
  els.stopJob.addEventListener('click', () => state.busy?.abort());
}
