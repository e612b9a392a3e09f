/**
 * One paired trial: the two conditions' motion on two stages side by side, posed from one audio clock (the clip's
 * audio, played once for both), answers unlocked only after the pair has played to the end; every interaction
 * logged with its time since the trial was shown.
 */
import type { MotionClip } from '../../src/motion/clip';
import { ALL_ON, type LifeToggles } from '../../src/motion/life';
import { rasterizeMarking } from '../../src/motion/marking';
import { Stage } from '../../src/stage/stage';
import { type Clip, retryAfter, type StudyEvent, scaleLabels, scales, type Trial, trialFile } from './api';
import { addLife } from './life';
import { SeekLog } from './seeks';

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;

/** A stimulus, waited for as the server asks when it is rate-limited (429) or busy (503), a few times. */
async function stimulus(url: string): Promise<Response> {
  for (let attempt = 0; ; attempt++) {
    const r = await fetch(url);
    if (r.ok) return r;
    if ((r.status !== 429 && r.status !== 503) || attempt >= 5)
      throw new Error(`a stimulus is missing (${url}, HTTP ${r.status})`);
    await new Promise((res) => setTimeout(res, 1000 * retryAfter(r)));
  }
}

async function motionOf(url: string, frames: number): Promise<MotionClip> {
  const r = await stimulus(url);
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

type Log = (type: string) => unknown;

/** When the pair first played to the end (performance.now()), or null before. */
interface Progress {
  endedAt: number | null;
}

/** Shows the two conditions, as videos or as motion on the two stages; returns the stages posed (none for videos). */
async function showStimuli(
  trial: Trial,
  clip: Clip,
  videos: boolean,
  life: LifeToggles,
  vids: HTMLVideoElement[],
): Promise<Stage[]> {
  for (const [i, id] of ['left', 'right'].entries()) {
    $(id).hidden = videos;
    vids[i].hidden = !videos;
  }
  if (videos) {
    vids[0].src = trialFile(trial, 'left', 'webm');
    vids[1].src = trialFile(trial, 'right', 'webm');
    return [];
  }
  const [l, r] = await Promise.all([
    motionOf(trialFile(trial, 'left', 'f32'), clip.frames),
    motionOf(trialFile(trial, 'right', 'f32'), clip.frames),
  ]);
  const [sl, sr] = theStages();
  const marking = rasterizeMarking(clip.marking, clip.frames);
  await addLife(clip.audio, marking, [l, r]);
  for (const s of [sl, sr]) s.setLifeToggles(life);
  l.marking = marking;
  r.marking = marking;
  sl.setMotion(l);
  sr.setMotion(r);
  return [sl, sr];
}

/** The trial's event log, its times since now and each with the audio's position. */
function eventLog(audio: HTMLAudioElement): { events: StudyEvent[]; log: Log } {
  const t0 = performance.now();
  const events: StudyEvent[] = [{ type: 'shown', t: 0 }];
  const log = (type: string) =>
    events.length < 490 && events.push({ type, t: performance.now() - t0, at: audio.currentTime });
  return { events, log };
}

/** Loads the trial's note image into the notes over both stages (an attention check's instruction is drawn in it;
 * every other trial's is transparent: the page itself cannot tell them apart). */
async function loadNote(trial: Trial, notes: HTMLImageElement[]): Promise<void> {
  const url = trialFile(trial, 'note', 'png');
  const image = URL.createObjectURL(await (await stimulus(url)).blob());
  await Promise.all(
    notes.map((n) => {
      if (n.src.startsWith('blob:')) URL.revokeObjectURL(n.src);
      n.src = image;
      return n.decode().catch(() => {
        throw new Error(`a stimulus is damaged (${url})`);
      });
    }),
  );
}

/** Keeps the videos on the one audio clock, playing and pausing with it. */
function followAudio(vids: HTMLVideoElement[], audio: HTMLAudioElement, t: number): void {
  for (const v of vids) {
    if (Math.abs(v.currentTime - t) > 0.05) v.currentTime = Math.min(t, v.duration || t);
    if (!audio.paused && !audio.ended && v.paused) void v.play().catch(() => {});
    if ((audio.paused || audio.ended) && !v.paused) v.pause();
  }
}

/** Shows the note from a quarter of the clip until 85% of it, and again once it has ended. */
function showNote(notes: HTMLElement[], t: number, seconds: number, ended: () => boolean): void {
  const show = t > 0.25 * seconds && (t < 0.85 * seconds || ended());
  for (const n of notes) n.hidden = !show;
}

/** Draws every frame from the audio clock; returns the function that stops it. */
function drawLoop(
  audio: HTMLAudioElement,
  shown: Stage[],
  vids: HTMLVideoElement[],
  notes: HTMLElement[],
  seconds: number,
): () => void {
  let raf = 0;
  const draw = () => {
    const t = audio.currentTime;
    for (const s of shown) s.render(t);
    followAudio(vids, audio, t);
    showNote(notes, t, seconds, () => audio.ended);
    raf = requestAnimationFrame(draw);
  };
  draw();
  return () => cancelAnimationFrame(raf);
}

/** Fills the answers with the scale's choices, locked until the pair has played to the end. */
function fillAnswers(scale: number): HTMLElement {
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
  return answers;
}

/** Toggles the pair's fullscreen view, logging the request. */
function toggleFullscreen(log: Log): void {
  log('fullscreen');
  const pair = document.querySelector('.pair') as HTMLElement;
  if (document.fullscreenElement) void document.exitFullscreen();
  else void pair.requestFullscreen?.().catch(() => {});
}

/** The keyboard: space plays, F toggles fullscreen, 1–5 answer (keys on a focused button are the button's). */
function keyHandler(onPlay: () => void, onFull: () => void, answers: HTMLElement): (e: KeyboardEvent) => void {
  return (e) => {
    if (e.target instanceof HTMLButtonElement && (e.key === ' ' || e.key === 'Enter')) return;
    if (e.key === ' ') {
      e.preventDefault();
      onPlay();
    } else if (e.key.toLowerCase() === 'f') onFull();
    else if (/^[1-5]$/.test(e.key)) answers.querySelectorAll('button')[Number(e.key) - 1]?.click();
  };
}

/** Plays the pair, logging a play or a replay; a replay after the end starts from the beginning. */
function playHandler(audio: HTMLAudioElement, seeks: SeekLog, status: HTMLElement, log: Log): () => void {
  let plays = 0;
  return () => {
    plays++;
    log(plays > 1 ? 'replay' : 'play');
    if (seeks.rewind(audio.currentTime)) audio.currentTime = 0;
    void audio.play().catch((e) => (status.textContent = `The audio cannot play: ${(e as Error).message}`));
  };
}

/** Opens the answers once the pair has played to the end, and says so. */
function unlockAnswers(answers: HTMLElement, status: HTMLElement, play: HTMLButtonElement): void {
  for (const b of answers.querySelectorAll('button')) b.disabled = false;
  status.textContent = 'Which looks more natural? You may play the pair again.';
  play.textContent = 'Play again (space)';
}

/** Wires play, fullscreen, the keys and the page's events to the log; all end with the returned controller. */
function wireControls(audio: HTMLAudioElement, answers: HTMLElement, log: Log, progress: Progress): AbortController {
  const status = $('trial-status');
  status.textContent = 'Play the pair; the answers open once it has played to the end.';
  const play = $<HTMLButtonElement>('play');
  play.textContent = 'Play (space)';
  const seeks = new SeekLog();
  const onPlay = playHandler(audio, seeks, status, log);
  const onEnded = () => {
    log('ended');
    if (progress.endedAt === null) progress.endedAt = performance.now();
    unlockAnswers(answers, status, play);
  };
  const onFull = () => toggleFullscreen(log);
  play.onclick = onPlay;
  $('fullscreen').onclick = onFull;
  const listening = new AbortController();
  const on = { signal: listening.signal };
  audio.addEventListener('ended', onEnded, on);
  audio.addEventListener('seeked', () => seeks.seeked() && log('seek'), on);
  audio.addEventListener('pause', () => !audio.ended && log('pause'), on);
  window.addEventListener('blur', () => log('blur'), on);
  window.addEventListener('focus', () => log('focus'), on);
  window.addEventListener('keydown', keyHandler(onPlay, onFull, answers), on);
  play.focus();
  return listening;
}

/** Resolves with the first answer chosen after the pair has played to the end. */
function awaitAnswer(answers: HTMLElement, log: Log, progress: Progress, events: StudyEvent[]): Promise<Answer> {
  return new Promise<Answer>((resolve) => {
    answers.onclick = (e) => {
      const b = (e.target as HTMLElement).closest('button');
      if (!b || b.disabled || progress.endedAt === null) return;
      log('answer');
      resolve({ choice: b.dataset.choice!, responseMs: performance.now() - progress.endedAt, events });
    };
  });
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
  const notes = Array.from(document.querySelectorAll<HTMLImageElement>('#trial .note'));
  const [shown] = await Promise.all([showStimuli(trial, clip, videos, life, vids), loadNote(trial, notes)]);
  const audio = $<HTMLAudioElement>('audio');
  audio.src = clip.audio;
  const { events, log } = eventLog(audio);
  const progress: Progress = { endedAt: null };
  const stopDrawing = drawLoop(audio, shown, videos ? vids : [], notes, clip.seconds);
  const answers = fillAnswers(scale);
  const listening = wireControls(audio, answers, log, progress);
  onShown();
  try {
    return await awaitAnswer(answers, log, progress, events);
  } finally {
    stopDrawing();
    audio.pause();
    for (const v of vids) v.pause();
    listening.abort();
    for (const n of notes) n.hidden = true;
  }
}
