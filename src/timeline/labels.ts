/**
 * Speaker labels in and out: Audacity label tracks ("start<TAB>end<TAB>label",
 * label P1/P2/P3 or 1/2/3) and CSV ("start,end,speaker", speaker 0/1/2 — the
 * corpus format of export/s2m/data/sessions.py). Import checks every line and
 * refuses the whole file with a message naming the line, so a bad file never
 * replaces the marking the user has.
 */
import { PEOPLE } from '../contracts';
import type { Segment } from '../motion/marking';

export class LabelError extends Error {
  override name = 'LabelError';
}

function who(label: string, zeroBased: boolean): number | null {
  const m = /^\s*(?:p|person|speaker|spk)?\s*([0-9]+)\s*$/i.exec(label);
  if (!m) return null;
  const n = Number(m[1]) - (zeroBased ? 0 : 1);
  return n >= 0 && n < PEOPLE ? n : null;
}

function time(s: string): number {
  return /^\s*-?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?\s*$/i.test(s) ? Number(s) : NaN;
}

/**
 * Parse an Audacity label track or a CSV file (detected from the first line).
 * `duration` (seconds) rejects times past the end of the audio.
 */
export function parseLabels(text: string, fileName = 'the label file', duration?: number): Segment[] {
  const lines = text.replace(/^\uFEFF/, '').split(/\r?\n/);
  const first = lines.find((l) => l.trim() !== '') ?? '';
  const csv = /^\s*start\s*,\s*end\s*,\s*speaker\s*$/i.test(first);
  const segs: Segment[] = [];
  const fail = (i: number, msg: string) => {
    throw new LabelError(`${fileName}, line ${i + 1}: ${msg}. Nothing was imported; your marking is unchanged.`);
  };
  let header = csv;
  lines.forEach((line, i) => {
    if (line.trim() === '') return;
    if (header) {
      header = false;
      return;
    }
    // Audacity writes a spectral-selection line "\\t<f0>\\t<f1>" under a label.
    if (!csv && line.startsWith('\\')) return;
    const cols = csv ? line.split(',') : line.split('\t');
    if (cols.length < 3)
      fail(
        i,
        csv
          ? `expected "start,end,speaker", got "${line.trim()}"`
          : `expected "start<TAB>end<TAB>label" (label P1, P2 or P3), got "${line.trim()}"`,
      );
    const start = time(cols[0]);
    const end = time(cols[1]);
    if (!Number.isFinite(start) || !Number.isFinite(end))
      fail(i, `the times "${cols[0].trim()}" and "${cols[1].trim()}" must be numbers of seconds`);
    const label = cols
      .slice(2)
      .join(csv ? ',' : '\t')
      .trim();
    const p = who(label, csv);
    if (p === null)
      fail(
        i,
        csv
          ? `speaker must be 0, 1 or 2, got "${label}"`
          : `label must name an interlocutor (P1, P2 or P3), got "${label}"`,
      );
    if (start < 0) fail(i, `starts at ${start} s, before the recording begins (0 s)`);
    if (end <= start) fail(i, `ends (${end} s) before it starts (${start} s)`);
    if (duration !== undefined && end > duration + 0.05)
      fail(
        i,
        `ends at ${end.toFixed(2)} s, past the end of the audio (${duration.toFixed(2)} s): is it the label file of another recording?`,
      );
    segs.push({ start, end: duration !== undefined ? Math.min(end, duration) : end, who: p! });
  });
  if (segs.length === 0)
    throw new LabelError(
      `${fileName} has no labels. Expected lines "start<TAB>end<TAB>P1" (Audacity) or a CSV with the header "start,end,speaker".`,
    );
  return segs.sort((a, b) => a.start - b.start || a.who - b.who);
}

const fmt = (t: number) => t.toFixed(6).replace(/0+$/, '').replace(/\.$/, '');

/** Audacity label track (File ▸ Import ▸ Labels in Audacity opens it). */
export function formatAudacity(segs: Segment[]): string {
  return [...segs]
    .sort((a, b) => a.start - b.start)
    .map((s) => `${fmt(s.start)}\t${fmt(s.end)}\tP${s.who + 1}\n`)
    .join('');
}

/** CSV with the header start,end,speaker (0-based), as the Python importer reads it. */
export function formatCsv(segs: Segment[]): string {
  return (
    'start,end,speaker\n' +
    [...segs]
      .sort((a, b) => a.start - b.start)
      .map((s) => `${fmt(s.start)},${fmt(s.end)},${s.who}\n`)
      .join('')
  );
}
