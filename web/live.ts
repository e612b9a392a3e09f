/**
 * The Live page (web/live.html): live motion from a simulated call (three recordings over loopback WebRTC, the
 * sample conversation's three voices) or one microphone marked with held keys 1/2/3. window.__live lets the
 * browser test and the bench run a call and read its latency (web/live/measure.ts).
 */

import { FPS } from '../src/contracts';
import { defineS2MConversation, type S2MConversation } from '../src/element/conversation';
import { quantile } from '../src/live/quantile';
import { describeModel } from '../src/model/describe';
import { liveLookahead, type ModelMeta } from '../src/model/meta';
import { parseLabels } from '../src/timeline/labels';
import { type SimulatedCall, simulateCall } from './live/call';
import { measureLatency, type Shown, turnOnsets } from './live/measure';

defineS2MConversation();
const el = document.getElementById('live') as S2MConversation;
const $ = (id: string) => document.getElementById(id) as HTMLElement;
const buttons = {
  call: $('call') as HTMLButtonElement,
  mic: $('mic') as HTMLButtonElement,
  stop: $('stop') as HTMLButtonElement,
};
let call: SimulatedCall | null = null;
let mic: MediaStream | null = null;
let shown: Shown[] = [];
/** Frames as they arrive from the Worker (the latency a hidden tab still has: no drawing there). */
let arrived: { wall: number; heardAt: number; speaking: number[] }[] = [];
el.addEventListener('live', (e) => {
  const s = el.liveSession;
  if (recording && s)
    arrived.push({ wall: performance.now(), heardAt: s.frameWall(e.detail.first), speaking: e.detail.speaking });
});
let recording = false;
let statsTimer = 0;

el.addEventListener('error', (e) => {
  $('error').textContent = e.detail.message;
});
el.addEventListener('ready', (e) => {
  const d = e.detail;
  $('model-line').textContent =
    `Model: ${d.model} (${d.variant}), ${d.threads} inference Worker${d.threads === 1 ? '' : 's'} (live mode's generator runs in the first).`;
});

function running(on: boolean): void {
  buttons.call.disabled = on;
  buttons.mic.disabled = on;
  buttons.stop.disabled = !on;
  clearInterval(statsTimer);
  if (on)
    statsTimer = window.setInterval(() => {
      const s = el.liveSession?.stats();
      if (s)
        $('stats').textContent =
          `generator ${s.generateMsP50.toFixed(0)} ms per window (p95 ${s.generateMsP95.toFixed(0)}), ` +
          `CPU for live motion ${(s.cpuShare * 100).toFixed(0)} % of one core, shown ${((s.delayFrames / 30) * 1000).toFixed(0)} ms behind the audio` +
          (s.dropped ? `, ${s.dropped} frames skipped to keep up` : '');
    }, 1000);
}

/**
 * Record the pose the stage shows at each instant (every 10 ms, for the latency measure: the pipeline's latency,
 * not this machine's frame rate; software WebGL in a headless test draws a few frames a second), and count
 * animation frames to report that rate beside it.
 */
let animationFrames = 0;
function countFrames(): void {
  animationFrames++;
  requestAnimationFrame(countFrames);
}
requestAnimationFrame(countFrames);
setInterval(() => {
  const s = el.liveSession;
  const p = s?.pose();
  if (p && s && recording)
    shown.push({
      wall: performance.now(),
      heardAt: s.frameWall(p.frame),
      pose: p.pose.slice(),
      marking: p.marking.slice(),
    });
}, 10);

let startedAt = 0;
/** The call's turns: who starts speaking when (seconds after the call starts). */
let turnStarts: { who: number; at: number }[] = [];
/**
 * A simulated call of the sample `loops` times (each its first `length` seconds, default all of it); resolves with
 * its length and the number of turns that start in it.
 */
async function startCall(loops = 1, length?: number): Promise<{ turns: number; seconds: number } | null> {
  stop();
  $('error').textContent = '';
  const labels = await (await fetch('samples/conversation.txt')).text();
  call = await simulateCall(['samples/P1.ogg', 'samples/P2.ogg', 'samples/P3.ogg'], loops, length);
  const loop = call.seconds / loops;
  const turns = parseLabels(labels, 'samples/conversation.txt').filter((t) => t.start < loop);
  shown = [];
  arrived = [];
  animationFrames = 0;
  recording = true;
  if (!(await el.setStreams(call.streams))) return null;
  running(true);
  turnStarts = Array.from({ length: loops }, (_, l) =>
    turns.map((t) => ({ who: t.who, at: t.start + l * loop })),
  ).flat();
  startedAt = call.play();
  return { turns: turns.length * loops, seconds: call.seconds };
}

async function startMic(): Promise<void> {
  stop();
  $('error').textContent = '';
  try {
    mic = await navigator.mediaDevices.getUserMedia({ audio: { echoCancellation: true, noiseSuppression: true } });
  } catch (e) {
    const name = (e as DOMException).name;
    $('error').textContent =
      name === 'NotAllowedError'
        ? 'The microphone was not allowed: allow it for this page (the icon in the address bar) and press the button again.'
        : name === 'NotFoundError'
          ? 'No microphone was found: connect one and press the button again.'
          : `The microphone could not be opened (${(e as Error).message}).`;
    return;
  }
  if (await el.setStreams([mic])) running(true);
}

function stop(): void {
  recording = false;
  void el.setStreams(null);
  call?.close();
  call = null;
  for (const t of mic?.getTracks() ?? []) t.stop();
  mic = null;
  running(false);
}

const KEYS: Record<string, number> = { Digit1: 0, Digit2: 1, Digit3: 2, Numpad1: 0, Numpad2: 1, Numpad3: 2 };
for (const type of ['keydown', 'keyup'] as const)
  window.addEventListener(type, (e) => {
    const who = KEYS[e.code];
    if (who !== undefined && !e.repeat) el.setHeld(who, type === 'keydown');
  });
buttons.call.onclick = () => void startCall();
buttons.mic.onclick = () => void startMic();
buttons.stop.onclick = stop;
// the generator live mode uses on this element (its live-model attribute, the manifest's `live` one, or its model)
void el
  .liveModel()
  .then((meta: ModelMeta) => {
    const ahead = liveLookahead(meta);
    const wait = Math.round((ahead * 1000) / FPS);
    $('live-model').textContent =
      meta.sizes.causal !== true
        ? `Live motion: ${meta.name} (not causal: each window's newest frames).`
        : `Live motion: ${meta.name}, a causal generator: each pose from the speech up to it${ahead ? ` and ${wait} ms after it, which live mode waits for` : ''}.`;
    $('live-model').title = describeModel(meta);
  })
  .catch((e: Error) => {
    $('live-model').textContent = `Live motion: ${e.message}`;
  });

(window as unknown as { __live: unknown }).__live = {
  startCall,
  startMic,
  stop,
  el,
  /** Latency from each turn's audible onset in the streams (run before stop()). */
  latency() {
    const s = el.liveSession;
    const onsets = turnOnsets(shown, s ? s.audibleOnsets : []);
    const l = measureLatency(shown, onsets);
    const arrival = onsets
      .map((o) => arrived.find((x) => x.wall >= o.wall && x.heardAt >= o.wall - 100 && x.speaking[o.who] > 0.5))
      .map((a, i) => (a ? a.wall - onsets[i].wall : Number.NaN))
      .filter((x) => !Number.isNaN(x));
    // each onset's value too (with 8 onsets a p95 is their maximum: one slow onset is worth seeing)
    const q = (xs: number[]) => ({
      n: xs.length,
      p50: quantile(xs, 0.5),
      p95: quantile(xs, 0.95),
      each: xs.map(Math.round),
    });
    // speech onset → the speaker's mouth known open on the page (it follows the audio heard, ahead of the generated
    // body; the stage shows it at its next frame)
    const opened = s ? s.mouthOpened : [];
    const mouthMs = onsets
      .map((o) => opened.find((x) => x.who === o.who && x.wall >= o.wall - 100))
      .map((x, i) => (x ? x.wall - onsets[i].wall : Number.NaN))
      .filter((x) => !Number.isNaN(x));
    const all = s ? s.audibleOnsets : [];
    // a turn is heard when its speaker's stream turned audible near its labelled start (WebRTC adds tens of ms)
    const heard = turnStarts.filter((t) =>
      all.some((o) => o.who === t.who && Math.abs(o.wall - (startedAt + t.at * 1000) - 250) <= 550),
    );
    return {
      onsets: onsets.length,
      turnsHeard: heard.length,
      speaker: q(l.speakerMs),
      arrival: q(arrival),
      mouth: q(mouthMs),
      gaze: q(l.gazeMs),
      armRatio: q(l.armRatio),
      samples: shown.length,
      /** The longest time without a pose to show (ms): a live pose must be there all along. */
      maxGapMs: shown.reduce((g, x, i) => (i ? Math.max(g, x.wall - shown[i - 1].wall) : g), 0),
      animationFps: animationFrames / ((performance.now() - startedAt) / 1000),
    };
  },
};
