/**
 * The participant page (served by python -m s2m.study serve): consent, instructions, a sound check, the paired
 * trials of the server's schedule, and the completion code. The server holds the answers; a reload resumes at the
 * first unanswered trial with the earlier ones kept. While a session is open the page sends a heartbeat, so time
 * on the instructions, the sound check or a long trial keeps the slot; a session the server expired anyway ends on
 * its own page (the spec's timed-out code or what to do on Prolific), not in a reload loop.
 */
import { Api, isExpired, type Spec, type State, StudyError } from './api';
import { specLife } from './life';
import { soundCheck } from './sound-check';
import { runTrial } from './trial';

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const sections = ['message', 'consent', 'instructions', 'audio-check', 'trial', 'done'];
const show = (id: string) => {
  for (const s of sections) $(s).hidden = s !== id;
};
const page = { step: 'loading', trial: -1, spec: null as Spec | null, state: null as State | null };
(window as unknown as { __study: unknown }).__study = page; // what the browser test reads

function fail(message: string, reload = true): void {
  page.step = 'message';
  $('message-text').textContent = message;
  $('reload').hidden = !reload;
  $('reload').onclick = () => location.reload();
  show('message');
}

const click = (id: string) => new Promise<void>((r) => ($(id).onclick = () => r()));

/** The end of a session the server expired: its message, the timed-out code if the study has one, no reload. */
function expired(e: StudyError): void {
  page.step = 'expired';
  $('done-title').textContent = 'The study has ended for you';
  $('done-text').textContent = e.message;
  $('done-code').textContent = e.data.code ? `Your code: ${e.data.code}` : '';
  const a = $<HTMLAnchorElement>('done-link');
  a.hidden = !e.data.redirect;
  if (e.data.redirect) a.href = e.data.redirect;
  show('done');
}

/** Tell the server, while the page is open, that the participant is still here. */
function keepAlive(api: Api, seconds: number): void {
  let beating = false; // one beat at a time: a slow server does not pile them up
  const timer = setInterval(() => {
    if (beating) return;
    beating = true;
    api
      .heartbeat()
      .catch((e) => {
        if (!isExpired(e)) return; // a missed beat is retried by the next one
        clearInterval(timer);
        expired(e);
      })
      .finally(() => (beating = false));
  }, seconds * 1000);
}

function viewportProblem(spec: Spec): string | null {
  const { minWidth, minHeight, desktopOnly } = spec.display;
  if (desktopOnly && matchMedia('(pointer: coarse)').matches && !matchMedia('(pointer: fine)').matches)
    return 'This study needs a desktop or laptop computer with a mouse or trackpad; please open the link there.';
  if (innerWidth < minWidth || innerHeight < minHeight)
    return `This study needs a window of at least ${minWidth} × ${minHeight} pixels (yours is ${innerWidth} × ${innerHeight}). Make the window larger (or leave full screen off) — the page continues by itself.`;
  return null;
}

async function waitForViewport(spec: Spec): Promise<void> {
  let why = viewportProblem(spec);
  while (why) {
    fail(why, false);
    await new Promise((r) => addEventListener('resize', r, { once: true }));
    why = viewportProblem(spec);
  }
}

/** The Prolific ids of the link (null for an anonymous study), then the address without them. */
function readProlific(spec: Spec): Record<string, string> | null {
  const q = new URLSearchParams(location.search);
  const prolific =
    spec.recruitment.mode === 'prolific'
      ? {
          PROLIFIC_PID: q.get('PROLIFIC_PID') ?? '',
          STUDY_ID: q.get('STUDY_ID') ?? '',
          SESSION_ID: q.get('SESSION_ID') ?? '',
        }
      : null;
  // the Prolific id stays out of the address bar (and of history) once read
  if (q.has('PROLIFIC_PID')) history.replaceState(null, '', location.pathname);
  return prolific;
}

/** Asks for consent unless this browser gave it and holds a session. */
async function askConsent(api: Api, spec: Spec): Promise<void> {
  const consentKey = `s2m-study:${spec.id}:consent`;
  if (api.token && localStorage.getItem(consentKey)) return;
  page.step = 'consent';
  $('consent-text').textContent = spec.texts.consent;
  show('consent');
  $('agree').focus();
  await click('agree');
  localStorage.setItem(consentKey, '1');
}

/** The instructions, then the sound check if the study has one. */
async function instruct(spec: Spec): Promise<void> {
  page.step = 'instructions';
  $('instructions-text').textContent = spec.texts.instructions;
  show('instructions');
  $('begin').focus();
  await click('begin');
  if (spec.checks.audioCheck) {
    page.step = 'sound-check';
    show('audio-check');
    await soundCheck();
  }
}

/** The progress bar: trials answered of the schedule's total. */
function showProgress(state: State): void {
  const progress = $<HTMLProgressElement>('progress');
  progress.max = state.total;
  progress.value = Object.keys(state.answered).length;
}

/** Runs every unanswered trial of the schedule from `state.next` on, sending each answer. */
async function runTrials(api: Api, spec: Spec, state: State): Promise<void> {
  $('question').textContent = spec.texts.question;
  const clips = new Map(spec.clips.map((c) => [c.id, c]));
  for (let i = state.next; i < state.total; i++) {
    const trial = state.schedule[i];
    if (trial.id in state.answered) continue;
    page.step = 'loading-trial';
    page.trial = i;
    show('trial');
    const a = await runTrial(
      trial,
      clips.get(trial.clip)!,
      spec.scale,
      () => (page.step = 'trial'),
      spec.stimuli === 'webm',
      specLife(spec.life),
    );
    await api.answer({ trial: trial.id, ...a });
    state = { ...state, answered: { ...state.answered, [trial.id]: a.choice }, next: i + 1 };
    page.state = state;
    showProgress(state);
  }
}

/** Finishes the session and shows its completion code (and the way back to Prolific). */
async function finish(api: Api, spec: Spec): Promise<void> {
  const done = await api.finish();
  page.step = 'done';
  $('done-text').textContent = done.status === 'completed' ? spec.texts.thanks : spec.texts.screenedOut;
  $('done-code').textContent = `Your completion code: ${done.code}`;
  if (done.redirect) {
    const a = $<HTMLAnchorElement>('done-link');
    a.href = done.redirect;
    a.hidden = false;
  }
  show('done');
}

async function main(): Promise<void> {
  const spec = await Api.spec();
  page.spec = spec;
  $('title').textContent = spec.title;
  document.title = spec.title;
  const prolific = readProlific(spec);
  await waitForViewport(spec);
  const api = new Api(spec.id);
  api.onBusy = (s) =>
    ($('trial-status').textContent = `The study server is busy; your answer is kept and sent again in ${s} s.`);
  await askConsent(api, spec);
  const state = await api.session(prolific);
  page.state = state;
  keepAlive(api, spec.heartbeatSeconds);
  showProgress(state);
  if (state.next === 0) await instruct(spec);
  await runTrials(api, spec, state);
  await finish(api, spec);
}

main().catch((e) => {
  if (page.step === 'expired') return;
  if (isExpired(e)) return expired(e);
  const m = e instanceof StudyError ? e.message : `Something went wrong: ${(e as Error).message ?? e}.`;
  fail(`${m} Your earlier answers are saved; reload to continue.`);
});
