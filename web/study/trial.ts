/**
 * One paired trial: the two conditions' motion on two stages side by side, posed from one audio clock (the clip's
 * audio, played once for both), answers unlocked only after the pair has played to the end; every interaction
 * logged with its time since the trial was shown.
 */
import type { MotionClip } from '../../src/motion/clip';
import { ALL_ON, type LifeToggles } from '../../src/motion/life';
import { rasterizeMarking } from '../../src/motion/marking';
import { Stage } from '../../src/stage/stage';
import { type Clip, type StudyEvent, scaleLabels, scales, type Trial } from './api';
import { addLife } from './life';
import { SeekLog } from './seeks';

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;

async function motionOf(url: string, frames: number): Promise<MotionClip> {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`a stimulus is missing (${url}, HTTP ${r.status})`);
  const data = new Float32Array(await r.arrayBuffer());
  if (data.length !== frames * 132) throw new Error(`a stimulus is damaged (${url})`);
  return { frames, data };
}

let stages: [Stage, Stage] | null = null;

function theStages(): [Stage, Stage] {
  if (!stages) {
    stages = [new Stage($('left')), new Stage($('right'))];
    for (const s of stages) s.setCamera('overview');
  }
  const w = $<HTMLCanvasElement>('left').clientWidth || 640;
  for (const s of stages) s.resize(w, Math.round(w / 1.6));
  return stages;
}

export interface Answer {
  choice: string;
  responseMs: number;
  events: StudyEvent[];
}

/** Show the trial; resolves with the participant's answer. */
export async function runTrial(
  trial: Trial,
  clip: Clip,
  scale: number,
  onShown: () => void,
  videos = false,
  life: LifeToggles = ALL_ON,
): Promise<Answer> {
  const vids = [$<HTMLVideoElement>('left-video'), $<HTMLVideoElement>('right-video')];
  for (const [i, id] of ['left', 'right'].entries()) {
    $(id).hidden = videos;
    vids[i].hidden = !videos;
  }
  let sl: Stage | null = null;
  let sr: Stage | null = null;
  if (videos) {
    vids[0].src = clip.video![trial.left];
    vids[1].src = clip.video![trial.right];
  } else {
    const [l, r] = await Promise.all([
      motionOf(clip.motion[trial.left], clip.frames),
      motionOf(clip.motion[trial.right], clip.frames),
    ]);
    [sl, sr] = theStages();
    const marking = rasterizeMarking(clip.marking, clip.frames);
    await addLife(clip.audio, marking, [l, r]);
    for (const s of [sl, sr]) s.setLifeToggles(life);
    sl.setMotion(l, marking);
    sr.setMotion(r, marking);
  }
  const audio = $<HTMLAudioElement>('audio');
  audio.src = clip.audio;
  const t0 = performance.now();
  const events: StudyEvent[] = [{ type: 'shown', t: 0 }];
  const log = (type: string) =>
    events.length < 490 && events.push({ type, t: performance.now() - t0, at: audio.currentTime });
  let endedAt: number | null = null;
  let plays = 0;
  const notes = Array.from(document.querySelectorAll<HTMLElement>('#trial .note'));
  const note =
    trial.kind === 'attention'
      ? `Attention check: for this page, please answer “${scaleLabels[trial.expect!]}”.`
      : null;
  let raf = 0;
  const draw = () => {
    const t = audio.currentTime;
    sl?.render(t);
    sr?.render(t);
    if (videos)
      for (const v of vids) {
        // the videos follow the one audio clock
        if (Math.abs(v.currentTime - t) > 0.05) v.currentTime = Math.min(t, v.duration || t);
        if (!audio.paused && !audio.ended && v.paused) void v.play().catch(() => {});
        if ((audio.paused || audio.ended) && !v.paused) v.pause();
      }
    const show = note !== null && t > 0.25 * clip.seconds && (t < 0.85 * clip.seconds || audio.ended);
    for (const n of notes) {
      n.hidden = !show;
      if (show) n.textContent = note;
    }
    raf = requestAnimationFrame(draw);
  };
  draw();
  const answers = $('answers');
  answers.replaceChildren(
    answers.querySelector('legend') ?? '',
    ...scales[String(scale)].map((choice, i) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.textContent = `${scaleLabels[choice]} (${i + 1})`;
      b.dataset.choice = choice;
      b.disabled = true;
      return b;
    }),
  );
  const status = $('trial-status');
  status.textContent = 'Play the pair; the answers open once it has played to the end.';
  const play = $<HTMLButtonElement>('play');
  play.textContent = 'Play (space)';
  const seeks = new SeekLog();
  const onPlay = () => {
    plays++;
    log(plays > 1 ? 'replay' : 'play');
    if (seeks.rewind(audio.currentTime)) audio.currentTime = 0;
    void audio.play().catch((e) => (status.textContent = `The audio cannot play: ${(e as Error).message}`));
  };
  const onEnded = () => {
    log('ended');
    if (endedAt === null) endedAt = performance.now();
    for (const b of answers.querySelectorAll('button')) b.disabled = false;
    status.textContent = 'Which looks more natural? You may play the pair again.';
    play.textContent = 'Play again (space)';
  };
  const onSeek = () => seeks.seeked() && log('seek');
  const onPause = () => !audio.ended && log('pause');
  const onBlur = () => log('blur');
  const onFocus = () => log('focus');
  const onFull = () => {
    log('fullscreen');
    const pair = document.querySelector('.pair') as HTMLElement;
    if (document.fullscreenElement) void document.exitFullscreen();
    else void pair.requestFullscreen?.().catch(() => {});
  };
  const onKey = (e: KeyboardEvent) => {
    if (e.target instanceof HTMLButtonElement && (e.key === ' ' || e.key === 'Enter')) return;
    if (e.key === ' ') {
      e.preventDefault();
      onPlay();
    } else if (e.key.toLowerCase() === 'f') onFull();
    else if (/^[1-5]$/.test(e.key)) answers.querySelectorAll('button')[Number(e.key) - 1]?.click();
  };
  play.onclick = onPlay;
  $('fullscreen').onclick = onFull;
  const listening = new AbortController(); // every listener of this trial ends with it
  const on = { signal: listening.signal };
  audio.addEventListener('ended', onEnded, on);
  audio.addEventListener('seeked', onSeek, on);
  audio.addEventListener('pause', onPause, on);
  window.addEventListener('blur', onBlur, on);
  window.addEventListener('focus', onFocus, on);
  window.addEventListener('keydown', onKey, on);
  play.focus();
  onShown();
  try {
    return await new Promise<Answer>((resolve) => {
      answers.onclick = (e) => {
        const b = (e.target as HTMLElement).closest('button');
        if (!b || b.disabled || endedAt === null) return;
        log('answer');
        resolve({ choice: b.dataset.choice!, responseMs: performance.now() - endedAt, events });
      };
    });
  } finally {
    cancelAnimationFrame(raf);
    audio.pause();
    for (const v of vids) v.pause();
    listening.abort();
    for (const n of notes) n.hidden = true;
  }
}
