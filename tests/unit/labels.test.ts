/** src/timeline/labels.ts against the shared vector tests/vectors/labels.json (export/tests/shared/test_labels.py runs it too). */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { formatAudacity, formatCsv, LabelError, parseLabels } from '../../src/timeline/labels';

interface ReadCase {
  name: string;
  text: string;
  duration?: number;
  segments?: [number, number, number][];
  error?: { code: string; line: number | null; message?: string };
}
interface WriteCase {
  name: string;
  segments: [number, number, number][];
  audacity: string;
  csv: string;
}
const vector: { read: ReadCase[]; write: WriteCase[] } = JSON.parse(readFileSync('tests/vectors/labels.json', 'utf8'));
const MAX_MESSAGE = 310; // labels.py's bound plus " Nothing was imported; your marking is unchanged."
const toSegs = (rows: [number, number, number][]) => rows.map(([start, end, who]) => ({ start, end, who }));

describe('label import (tests/vectors/labels.json)', () => {
  it.each(vector.read.map((c) => [c.name, c] as const))('%s', (_name, c) => {
    if (c.segments) {
      expect(parseLabels(c.text, 'labels.txt', c.duration)).toEqual(toSegs(c.segments));
      return;
    }
    let err: unknown;
    try {
      parseLabels(c.text, 'labels.txt', c.duration);
    } catch (e) {
      err = e;
    }
    expect(err).toBeInstanceOf(LabelError);
    const e = err as LabelError;
    expect({ code: e.code, line: e.line }).toEqual({ code: c.error!.code, line: c.error!.line });
    expect(e.message.startsWith('labels.txt')).toBe(true);
    if (c.error!.line !== null) expect(e.message).toContain(`line ${c.error!.line}:`);
    expect(e.message).toContain(c.error!.message ?? '');
    expect(e.message).toContain('Nothing was imported; your marking is unchanged.');
    expect(e.message.length).toBeLessThanOrEqual(MAX_MESSAGE);
  });
});

describe('label export (tests/vectors/labels.json)', () => {
  it.each(vector.write.map((c) => [c.name, c] as const))('%s', (_name, c) => {
    const segs = toSegs(c.segments);
    expect(formatAudacity(segs)).toBe(c.audacity);
    expect(formatCsv(segs)).toBe(c.csv);
    if (segs.length === 0) return;
    // what the writers give, the reader reads back (times rounded to the microsecond)
    const want = [...segs].sort((a, b) => a.start - b.start || a.who - b.who);
    for (const text of [c.audacity, c.csv]) {
      const back = parseLabels(text);
      expect(back.map((s) => s.who)).toEqual(want.map((s) => s.who));
      back.forEach((s, i) => {
        expect(Math.abs(s.start - want[i].start)).toBeLessThanOrEqual(1e-6);
        expect(Math.abs(s.end - want[i].end)).toBeLessThanOrEqual(1e-6);
      });
    }
  });
});
