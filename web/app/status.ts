/**
 * The status bar: one line saying what is happening (with a progress bar for
 * long work), an optional "details" disclosure for the numbers developers want
 * (frames, windows, milliseconds), and the messages list (errors, warnings).
 */
import { els } from './dom';

/** Longest message shown; anything longer is cut (a message quoting a binary file must not cover the page). */
const MAX_MESSAGE = 400;

export function say(text: string, kind: 'error' | 'warn' | 'info' = 'info'): HTMLParagraphElement {
  const p = document.createElement('p');
  p.className = kind;
  p.textContent = text.length > MAX_MESSAGE ? `${text.slice(0, MAX_MESSAGE - 1)}…` : text;
  els.messages.append(p);
  return p;
}

export function clearMessages(): void {
  els.messages.replaceChildren();
}

/**
 * v in [0, 1]; -1 = under way, length unknown; null = idle. `details` (numbers
 * for the curious: frames, windows, timings) goes behind the "details" disclosure.
 */
export function setProgress(v: number | null, label = '', details = ''): void {
  els.progress.hidden = v === null;
  if (v !== null && v < 0) els.progress.removeAttribute('value');
  else if (v !== null) els.progress.value = v;
  els.status.textContent = label;
  els.details.hidden = details === '';
  const body = els.details.querySelector('span');
  if (body) body.textContent = details;
}

/** m:ss.s */
export const fmtTime = (t: number): string => `${Math.floor(t / 60)}:${(t % 60).toFixed(1).padStart(4, '0')}`;

export const errorText = (e: unknown): string => (e instanceof Error ? e.message : String(e));
export const isAbort = (e: unknown): boolean => e instanceof Error && e.name === 'AbortError';
