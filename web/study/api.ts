/**
 * The study server's API (export/s2m/study/server.py): the session token in a header, never in the URL. The page
 * sees conditions only as opaque tokens (the trials' left and right, the keys of each clip's motion and videos).
 */
import { studyContract as contract } from '../../src/contracts';

export interface Trial {
  id: string;
  kind: 'pair' | 'attention' | 'sanity';
  clip: string;
  left: string;
  right: string;
  expect?: 'left' | 'right';
}
export interface Clip {
  id: string;
  frames: number;
  seconds: number;
  audio: string;
  motion: Record<string, string>;
  /** Pre-rendered videos per condition (spec.stimuli 'webm'). */
  video?: Record<string, string>;
  marking: { start: number; end: number; who: number }[];
}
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

const tokenKey = (study: string) => `s2m-study:${study}:token`;

export class Api {
  token: string | null;
  constructor(readonly study: string) {
    this.token = localStorage.getItem(tokenKey(study));
  }

  private async call<T>(method: string, path: string, body?: unknown): Promise<T> {
    const headers: Record<string, string> = { 'Content-Type': 'application/json' };
    if (this.token) headers[contract.tokenHeader] = this.token;
    let r: Response | null = null;
    // a dropped connection is retried (every request is idempotent: an answer sent twice is stored once)
    for (let attempt = 0; r === null; attempt++) {
      try {
        r = await fetch(path, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
      } catch {
        if (attempt === 3) throw new StudyError('The study server cannot be reached; check your connection.', 0);
        await new Promise((res) => setTimeout(res, 500 * 2 ** attempt));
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

  /** A new session (Prolific parameters from the URL, or the anonymous link), or the one this browser holds. */
  async session(prolific: Record<string, string> | null): Promise<State> {
    if (this.token) {
      try {
        return (await this.call<{ state: State }>('POST', 'api/session', {})).state;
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

  answer(body: { trial: string; choice: string; responseMs: number; events: StudyEvent[] }) {
    return this.call<{ stored: boolean; duplicate: boolean }>('POST', 'api/trials', body);
  }

  /** The page is still open: the server keeps the slot (its silence starts again). */
  heartbeat() {
    return this.call<{ status: string }>('POST', 'api/heartbeat');
  }

  finish() {
    return this.call<{ status: string; code: string; redirect: string | null }>('POST', 'api/finish');
  }

  forget(): void {
    this.token = null;
    localStorage.removeItem(tokenKey(this.study));
  }
}
