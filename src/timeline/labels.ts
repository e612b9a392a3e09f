/**
 * Speaker labels in and out: Audacity label tracks ("start<TAB>end<TAB>label",
 * label P1/P2/P3 or 1/2/3, 1-based) and CSV ("start,end,speaker", speaker 0/1/2 —
 * the corpus format). export/s2m/shared/labels.py is the Python twin; both run every
 * case of tests/vectors/labels.json, where the rules are pinned down. Import
 * checks every line and refuses the whole file with a message naming the line,
 * so a bad file never replaces the marking the user has.
 */
import { MAX_PEOPLE } from '../contracts';
import type { Segment } from '../motion/marking';

/** What kind of problem a label file has (the `code` of tests/vectors/labels.json). */
export type LabelErrorCode =
  | 'not-text'
  | 'empty'
  | 'csv-header'
  | 'columns'
  | 'time'
  | 'label'
  | 'label-zero'
  | 'speaker'
  | 'negative'
  | 'order'
  | 'past-end';

export class LabelError extends Error {
  override name = 'LabelError';
  /** 1-based line of the problem; null when it concerns the whole file. */
  readonly line: number | null;
  readonly code: LabelErrorCode;
  constructor(message: string, code: LabelErrorCode, line: number | null = null) {
    super(message);
    this.code = code;
    this.line = line;
  }
}

const END_SLACK_S = 0.05; // an end this far past the audio is rounding and is clipped; further is an error
const EXCERPT_CHARS = 40; // longest quoted excerpt of a bad line
const NON_PRINTABLE_SHARE = 0.1; // more non-printable characters than this: not a text file
const UNCHANGED = ' Nothing was imported; your marking is unchanged.';

const trim = (s: string) => s.replace(/^[ \t\r]+|[ \t\r]+$/g, '');

function printable(c: string): boolean {
  const o = c.codePointAt(0)!;
  return !(o < 0x20 && c !== '\t' && c !== '\r' && c !== '\n') && !(o >= 0x7f && o <= 0x9f) && c !== '\uFFFD';
}

/** At most EXCERPT_CHARS printable characters of s (others become '?'), with '…' when cut. */
function excerpt(s: string): string {
  const cs = Array.from(trim(s).replace(/\t/g, ' '), (c) => (printable(c) ? c : '?'));
  return cs.length <= EXCERPT_CHARS ? cs.join('') : `${cs.slice(0, EXCERPT_CHARS).join('')}…`;
}

function time(s: string): number {
  const t = trim(s);
  return /^-?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$/.test(t) ? Number(t) + 0 : NaN;
}

const secs = (t: number) => t.toFixed(2);

/** Throws the LabelError of line i (0-based) of the file. */
type Fail = (i: number, code: LabelErrorCode, msg: string) => never;

/** The Fail of one file: its messages name the file and the line. */
function failer(fileName: string): Fail {
  return (i, code, msg) => {
    throw new LabelError(`${fileName}, line ${i + 1}: ${msg}${/[.?!]$/.test(msg) ? '' : '.'}${UNCHANGED}`, code, i + 1);
  };
}

/** Refuses a file that holds binary data (a NUL, or too many non-printable characters). */
function assertText(body: string, fileName: string): void {
  const chars = Array.from(body);
  const bad = chars.filter((c) => !printable(c)).length;
  if (body.includes('\0') || (chars.length > 0 && bad > NON_PRINTABLE_SHARE * chars.length))
    throw new LabelError(
      `${fileName} is not a text label file (it holds binary data). Expected an Audacity label track ` +
        `("start<TAB>end<TAB>P1") or a CSV with the header "start,end,speaker".${UNCHANGED}`,
      'not-text',
    );
}

/** The first non-blank line (-1: none) and whether it is the CSV header; refuses a CSV without that header. */
function detectFormat(lines: string[], fail: Fail): { first: number; csv: boolean } {
  const first = lines.findIndex((l) => trim(l) !== '');
  const csv = first >= 0 && /^start[ \t]*,[ \t]*end[ \t]*,[ \t]*speaker$/i.test(trim(lines[first]));
  if (!csv && first >= 0 && lines[first].includes(',') && !lines[first].includes('\t'))
    fail(
      first,
      'csv-header',
      `a CSV label file starts with the header "start,end,speaker", got "${excerpt(lines[first])}"`,
    );
  return { first, csv };
}

/** The 0-based speaker of a CSV line's label (one digit, 0 to 7: up to 8 people). */
function csvSpeaker(label: string, i: number, fail: Fail): number {
  if (!/^[0-9]$/.test(label) || Number(label) >= MAX_PEOPLE)
    fail(i, 'speaker', `speaker must be 0 to ${MAX_PEOPLE - 1} (0-based), got "${excerpt(label)}"`);
  return Number(label);
}

/** The 0-based speaker of an Audacity label (P1 … P8 or 1 … 8, with a few spelled-out prefixes). */
function audacitySpeaker(label: string, i: number, fail: Fail): number {
  const m = /^(?:p|person|speaker|spk)?[ \t]*([0-9]+)$/i.exec(label);
  const n = m ? Number(m[1]) : -1;
  if (n === 0)
    fail(
      i,
      'label-zero',
      `label "${excerpt(label)}": Audacity labels count from 1 (P1, P2, …); ` +
        'the 0-based format is CSV with the header start,end,speaker',
    );
  if (!(n >= 1 && n <= MAX_PEOPLE))
    fail(
      i,
      'label',
      `label must name one of up to ${MAX_PEOPLE} people (P1 … P${MAX_PEOPLE}), got "${excerpt(label)}"`,
    );
  return n - 1;
}

/** The end, clipped to the audio; refuses a label that starts at or ends well past its end. */
function clippedEnd(start: number, end: number, duration: number | undefined, i: number, fail: Fail): number {
  if (duration === undefined) return end;
  if (end > duration + END_SLACK_S || start >= duration) {
    const at = start >= duration ? `starts at ${secs(start)} s` : `ends at ${secs(end)} s`;
    fail(
      i,
      'past-end',
      `${at}, past the end of the audio (${secs(duration)} s): is it the label file of another recording?`,
    );
  }
  return Math.min(end, duration);
}

/** One line's segment, or null for a line that holds none (blank, the CSV header, an Audacity spectral selection). */
function parseLine(
  line: string,
  i: number,
  format: { first: number; csv: boolean },
  fail: Fail,
  duration?: number,
): Segment | null {
  const { first, csv } = format;
  if (trim(line) === '' || (csv && i === first)) return null;
  // Audacity writes a spectral-selection line "\<TAB>f0<TAB>f1" under a label.
  if (!csv && line.startsWith('\\')) return null;
  const cols = line.split(csv ? ',' : '\t');
  if (cols.length < 3)
    fail(
      i,
      'columns',
      csv
        ? `expected "start,end,speaker", got "${excerpt(line)}"`
        : `expected "start<TAB>end<TAB>label" (label P1 … P${MAX_PEOPLE}), got "${excerpt(line)}"`,
    );
  const start = time(cols[0]);
  const end = time(cols[1]);
  if (!Number.isFinite(start) || !Number.isFinite(end))
    fail(i, 'time', `the times "${excerpt(cols[0])}" and "${excerpt(cols[1])}" must be numbers of seconds`);
  const label = trim(cols.slice(2).join(csv ? ',' : '\t'));
  const who = csv ? csvSpeaker(label, i, fail) : audacitySpeaker(label, i, fail);
  if (start < 0) fail(i, 'negative', `starts at ${start} s, before the recording begins (0 s)`);
  if (end <= start) fail(i, 'order', `ends (${end} s) before it starts (${start} s)`);
  return { start, end: clippedEnd(start, end, duration, i, fail), who };
}

/**
 * Parse an Audacity label track or a CSV file (told apart by the first non-blank line).
 * `duration` (seconds): an end more than 50 ms past it is refused, a smaller overrun clipped.
 */
export function parseLabels(text: string, fileName = 'the label file', duration?: number): Segment[] {
  const body = text.startsWith('\uFEFF') ? text.slice(1) : text;
  assertText(body, fileName);
  const lines = body.split(/\r?\n/);
  const fail = failer(fileName);
  const format = detectFormat(lines, fail);
  const segs: Segment[] = [];
  lines.forEach((line, i) => {
    const seg = parseLine(line, i, format, fail, duration);
    if (seg) segs.push(seg);
  });
  if (segs.length === 0)
    throw new LabelError(
      `${fileName} has no labels. Expected lines "start<TAB>end<TAB>P1" (Audacity) ` +
        `or a CSV with the header "start,end,speaker".${UNCHANGED}`,
      'empty',
    );
  return segs.sort((a, b) => a.start - b.start || a.who - b.who);
}

/** t.toFixed(6) with trailing zeros trimmed (s2m.shared.labels.fmt_time is its Python twin). */
const fmt = (t: number) => t.toFixed(6).replace(/0+$/, '').replace(/\.$/, '');

const ordered = (segs: Segment[]) => [...segs].sort((a, b) => a.start - b.start);

/** Audacity label track (File ▸ Import ▸ Labels in Audacity opens it). */
export function formatAudacity(segs: Segment[]): string {
  return ordered(segs)
    .map((s) => `${fmt(s.start)}\t${fmt(s.end)}\tP${s.who + 1}\n`)
    .join('');
}

/** CSV with the header start,end,speaker (0-based), as the Python importer reads it. */
export function formatCsv(segs: Segment[]): string {
  return `start,end,speaker\n${ordered(segs)
    .map((s) => `${fmt(s.start)},${fmt(s.end)},${s.who}\n`)
    .join('')}`;
}
