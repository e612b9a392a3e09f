/**
 * The timeline and its controls: segments (marking), loop range, undo/redo,
 * overlaps, snapping, zoom. Owns the Timeline instance.
 */
import { featureConfig } from '../../src/contracts';
import { frameCount } from '../../src/features/framing';
import { overlapSeconds } from '../../src/motion/marking';
import { PERSON_COLORS } from '../../src/stage/stage';
import { Timeline } from '../../src/timeline/timeline';
import { persist, setViewSource } from './autosave';
import { $, els } from './dom';
import { refreshButtons } from './motion';
import { state } from './state';
import { fmtTime, say } from './status';

export const timeline = new Timeline(els.timeline, {
  colors: PERSON_COLORS,
  onChange: (s) => {
    state.project.segments = s;
    markingChanged();
    persist('doc');
  },
  onSeek: (t) => {
    els.player.currentTime = t;
  },
  onLoop: (range) => {
    state.project.view.loop = range;
    showLoop();
    persist('doc');
  },
  onView: () => persist('doc'),
  onSnap: (on) => {
    els.snap.checked = on;
  },
  clock: () => ({ time: els.player.currentTime, playing: !els.player.paused }),
});
setViewSource(() => timeline.view);

/** The marking changed (or the motion did): overlap warning, undo/redo, the Generate button. */
export function markingChanged(): void {
  const over = timeline.editor.overlaps();
  $('resolve').hidden = over.length === 0;
  $<HTMLButtonElement>('undo').disabled = !timeline.editor.canUndo;
  $<HTMLButtonElement>('redo').disabled = !timeline.editor.canRedo;
  const warn = els.messages.querySelector('.overlap');
  if (over.length && state.audio) {
    const secs = overlapSeconds(
      state.project.segments,
      frameCount(state.audio.mono16k.length, featureConfig.sampleRate),
    );
    const text = `${secs.toFixed(2)} s are marked for two people at once (hatched red). The model assumes one speaker at a time: generating passes both flags on as marked; "Resolve overlaps" gives the floor to whoever started later.`;
    if (warn) warn.textContent = text;
    else say(text, 'warn').classList.add('overlap');
  } else warn?.remove();
  refreshButtons();
}

export function showLoop(): void {
  const l = state.project.view.loop;
  timeline.setLoop(l);
  $('loop-state').textContent = l ? `loop ${fmtTime(l[0])}–${fmtTime(l[1])} (L clears)` : '';
}

export function installTimelineControls(): void {
  $('resolve').addEventListener('click', () => {
    const n = timeline.editor.resolveOverlaps();
    say(`Resolved ${n} overlap${n === 1 ? '' : 's'}: the later speaker takes the floor (Undo takes it back).`);
  });
  $('undo').addEventListener('click', () => timeline.editor.undo());
  $('redo').addEventListener('click', () => timeline.editor.redo());
  els.snap.checked = timeline.snapping;
  els.snap.addEventListener('change', () => timeline.setSnap(els.snap.checked));
  $('zoom-in').addEventListener('click', () => timeline.zoomBy(0.5, els.player.currentTime));
  $('zoom-out').addEventListener('click', () => timeline.zoomBy(2, els.player.currentTime));
}
