/** Playback: play/pause (Space), speed, the loop range, and the frame loop that poses the avatars on the audio clock. */
import { persist } from './autosave';
import { $, els } from './dom';
import { stage } from './services';
import { state } from './state';
import { fmtTime, setProgress } from './status';
import { timeline } from './timeline-panel';

export function togglePlay(): void {
  if (!state.audio) return;
  const p = els.player;
  if (!p.paused) {
    p.pause();
    return;
  }
  if (!state.clip)
    setProgress(
      null,
      'No motion yet: the avatars stay at rest. Mark who speaks and press Generate motion to animate them.',
    );
  void p.play();
}

export function setSpeed(v: number): void {
  els.player.playbackRate = v;
  els.player.preservesPitch = true;
  $<HTMLSelectElement>('speed').value = String(v);
  state.project.view.speed = v;
}

let lastT = -1;
let drawn = false; // the first draw is marked for npm run bench:visit
const clock = $('clock');
function frame(): void {
  const p = els.player;
  let t = p.currentTime;
  const loop = state.project.view.loop;
  if (loop && !p.paused && !state.busy && t >= loop[1]) {
    p.currentTime = loop[0];
    t = loop[0];
  }
  stage.render(t);
  if (!drawn) {
    drawn = true;
    performance.mark('s2m:first-draw');
  }
  if (t !== lastT) timeline.setPlayhead(t);
  const text = `${fmtTime(t)} / ${fmtTime(state.audio?.duration ?? 0)}`;
  if (clock.textContent !== text) clock.textContent = text;
  lastT = t;
  requestAnimationFrame(frame);
}

export function installPlayback(): void {
  const p = els.player;
  els.play.addEventListener('click', togglePlay);
  p.addEventListener('play', () => {
    els.play.textContent = '❚❚ Pause';
  });
  p.addEventListener('pause', () => {
    els.play.textContent = '▶ Play';
    persist('doc');
  });
  p.addEventListener('seeked', () => persist('doc'));
  $<HTMLSelectElement>('speed').addEventListener('change', (e) => {
    setSpeed(Number((e.target as HTMLSelectElement).value));
    persist('doc');
  });
  document.addEventListener('keydown', (e) => {
    const t = e.target as HTMLElement;
    if (t.matches('input, select, textarea')) return;
    if (e.key === ' ' && !(t instanceof HTMLButtonElement) && !(t instanceof HTMLElement && t.closest('summary'))) {
      e.preventDefault();
      togglePlay();
    }
  });
  requestAnimationFrame(frame);
}
