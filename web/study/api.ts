/**
 * The study server's API (export/s2m/study/server.py): the session token in a header, never in the URL. Every trial
 * looks alike: its two sides and its note are opaque names of its own (contracts/study.json trialFile), so
 * the page knows no condition, no check and no expected answer; an attention check's instruction is drawn in its
 * note image, and the server scores it. A busy server (503, 429) is waited for as it asks, and an answer not yet
 * acknowledged is kept in this browser and sent again, after a reload too.
 */
import { studyContract as contract } from '../../src/contracts';

export interface Trial {
  id: string;
  clip: string;
  /** The opaque names of the trial's two sides and of its note image. */
  left: string;
  right: string;
  note: string;
}
export interface Clip {
  id: string;
  frames: number;
  seconds: number;
  audio: string;
  marking: { start: number; end: number; who: number }[];
}

/** The URL of a trial's side (motion .f32 or video .webm) or of its note (.png). */
export const trialFile = (trial: Trial, name: 'left' | 'right' | 'note', ext: 'f32' | 'webm' | 'png') =>
  `${contract.trialFile.replace('{trial}', trial.id).replace('{name}', trial[name])}.${ext}`;
export interface Spec {
  id: string;
  title: string;
  scale: number;
  clips: Clip[];
  texts: { consent: string; instructions: string; question: string; thanks: string; screenedOut: string };
  recruitment: { mode: 'prolific' | 'anonymous' };
  checks: { audioCheck?: boolean };
  display: { minWidth: number; minHeight: number; desktopOnly: boolean };
  stimuli?: 'live' | 'webm';
  /** Face and idle life on both stages (all on where the spec says nothing). */
  life?: Partial<{ mouths: boolean; blinks: boolean; breathing: boolean }>;
  /** How often the open page tells the server it is still there. */
  heartbeatSeconds: number;
}
export interface State {
  participant: number;
  status: string;
  schedule: Trial[];
  answered: Record<string, string>;
  next: number;
  total: number;
}
export type StudyEvent = { type: string; t: number; at?: number };
export type Submission = { trial: string; choice: string; responseMs: number; events: StudyEvent[] };

export const { scales, scaleLabels } = contract;

export class StudyError extends Error {
  constructor(
    message: string,
    readonly status: number,
    /** The server's answer (an expired session's carries its code and redirect). */
    readonly data: { code?: string | null; redirect?: string | null; expired?: boolean } = {},
  ) {
    super(message);
  }
}

/** The server released this participant's slot after a long silence (410): the study ends here, no reload. */
export const isExpired = (e: unknown): e is StudyError => e instanceof StudyError && e.status === 410;

/** A refusal that sending the same request again cannot change. */
const refusedForGood = (e: unknown) =>
  e instanceof StudyError && e.status >= 400 && e.status < 500 && ![401, 408, 429].includes(e.status);

const tokenKey = (study: string) => `s2m-study:${study}:token`;
const pendingKey = (study: string) => `s2m-study:${study}:pending`;
/** How long a busy server is waited for, in all, before the page says so (the answer stays kept). */
const BUSY_WAIT_S = 90;
const sleep = (ms: number) => new Promise((res) => setTimeout(res, ms));

/** The seconds a 503 or 429 asks the page to wait (Retry-After), within 1–15. */
export function retryAfter(r: Response): number {
  const s = Number(r.headers.get('Retry-After'));
  return Number.isFinite(s) ? Math.min(15, Math.max(1, s)) : 3;
}

export class Api {
  token: string | null;
  constructor(readonly study: string) {
    this.token = localStorage.getItem(tokenKey(study));
  }

  /** While the server is busy: the seconds the page waits before sending again (a status line may show it). */
  onBusy: (seconds: number) => void = () => {};

  private async call<T>(method: string, path: string, body?: unknown, waitIfBusy = true): Promise<T> {
    const headers: Record<string, string> = { 'Content-Type': 'application/json' };
    if (this.token) headers[contract.tokenHeader] = this.token;
    let r: Response | null = null;
    // a dropped connection and a busy server are retried (every request is idempotent: an answer sent twice is
    // stored once)
    for (let drops = 0, waited = 0; r === null; ) {
      try {
        r = await fetch(path, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
      } catch {
        if (drops >= 3) throw new StudyError('The study server cannot be reached; check your connection.', 0);
        await sleep(500 * 2 ** drops++);
        continue;
      }
      if (waitIfBusy && (r.status === 503 || r.status === 429) && waited < BUSY_WAIT_S) {
        const s = retryAfter(r);
        this.onBusy(s);
        await sleep(1000 * s);
        waited += s;
        r = null;
      }
    }
    const data = (await r.json().catch(() => ({}))) as T & { error?: string };
    if (!r.ok)
      throw new StudyError(
        data.error ?? `The study server answered ${r.status}.`,
        r.status,
        data as StudyError['data'],
      );
    return data;
  }

  static async spec(): Promise<Spec> {
    const r = await fetch('api/study');
    if (!r.ok) throw new StudyError(`The study could not be loaded (HTTP ${r.status}).`, r.status);
    return (await r.json()) as Spec;
  }

  /** A new session (Prolific parameters from the URL, or the anonymous link), or the one this browser holds (an
   * answer it kept but the server never acknowledged is sent first). */
  async session(prolific: Record<string, string> | null): Promise<State> {
    if (this.token) {
      try {
        return await this.resend((await this.call<{ state: State }>('POST', 'api/session', {})).state);
      } catch (e) {
        if (!(e instanceof StudyError) || e.status !== 401) throw e;
        this.forget(); // a token of another study database: start afresh
      }
    }
    const r = await this.call<{ token: string; state: State }>('POST', 'api/session', prolific ? { prolific } : {});
    this.token = r.token;
    localStorage.setItem(tokenKey(this.study), r.token);
    return r.state;
  }

  /** Sends an answer, kept in this browser until the server has acknowledged it or refused it for good (a 4xx
   * other than 401, 408 and 429: sending it again would be refused again). */
  async answer(body: Submission) {
    localStorage.setItem(pendingKey(this.study), JSON.stringify(body));
    try {
      const r = await this.call<{ stored: boolean; duplicate: boolean }>('POST', 'api/trials', body);
      localStorage.removeItem(pendingKey(this.study));
      return r;
    } catch (e) {
      if (refusedForGood(e)) localStorage.removeItem(pendingKey(this.study));
      throw e;
    }
  }

  /** state with the kept, unacknowledged answer sent (if it is one of this schedule's open trials). */
  private async resend(state: State): Promise<State> {
    const kept = localStorage.getItem(pendingKey(this.study));
    const body = kept ? (JSON.parse(kept) as Submission) : null;
    const open = body !== null && state.schedule.some((t) => t.id === body.trial) && !(body.trial in state.answered);
    if (!open) {
      localStorage.removeItem(pendingKey(this.study));
      return state;
    }
    try {
      await this.answer(body);
    } catch (e) {
      if (refusedForGood(e) && !isExpired(e)) return state; // the trial is shown again
      throw e;
    }
    const answered = { ...state.answered, [body.trial]: body.choice };
    const next = state.schedule.findIndex((t) => !(t.id in answered));
    return { ...state, answered, next: next < 0 ? state.total : next };
  }

  /** The page is still open: the server keeps the slot (its silence starts again). A busy server is not waited
   * for: the next beat comes soon. */
  heartbeat() {
    return this.call<{ status: string }>('POST', 'api/heartbeat', undefined, false);
  }

  finish() {
    return this.call<{ status: string; code: string; redirect: string | null }>('POST', 'api/finish');
  }

  forget(): void {
    this.token = null;
    localStorage.removeItem(tokenKey(this.study));
    localStorage.removeItem(pendingKey(this.study));
  }
}
