import { describe, expect, it } from 'vitest';
import { formatAudacity, formatCsv, LabelError, parseLabels } from '../../src/timeline/labels';

const segs = [
  { start: 0.5, end: 2.25, who: 0 },
  { start: 2.5, end: 4.125, who: 2 },
  { start: 4.2, end: 7.333333, who: 1 },
];

describe('label import/export', () => {
  it('round-trips Audacity label tracks and CSV', () => {
    expect(parseLabels(formatAudacity(segs))).toEqual(segs);
    expect(parseLabels(formatCsv(segs))).toEqual(segs);
    expect(formatAudacity(segs).split('\n')[0]).toBe('0.5\t2.25\tP1');
    expect(formatCsv(segs).split('\n').slice(0, 2)).toEqual(['start,end,speaker', '0.5,2.25,0']);
  });

  it('reads what Audacity writes: spectral lines, CRLF, a BOM, labels 1/2/3 and "Speaker 2"', () => {
    const text = '\uFEFF1.0\t2.0\t1\r\n\\\t100.0\t3000.0\r\n2.5\t3.0\tSpeaker 2\r\n3.5\t4\tp3\r\n';
    expect(parseLabels(text)).toEqual([
      { start: 1, end: 2, who: 0 },
      { start: 2.5, end: 3, who: 1 },
      { start: 3.5, end: 4, who: 2 },
    ]);
  });

  it.each([
    ['1.0\t2.0\n', /line 1: expected "start<TAB>end<TAB>label"/],
    ['1.0\tabc\tP1\n', /line 1: the times "1.0" and "abc" must be numbers/],
    ['1.0\t2.0\tP1\n3.0\t4.0\tBob\n', /line 2: label must name an interlocutor \(P1, P2 or P3\), got "Bob"/],
    ['1.0\t2.0\tP4\n', /label must name an interlocutor/],
    ['-1.0\t2.0\tP1\n', /starts at -1 s, before the recording begins/],
    ['3.0\t2.0\tP1\n', /ends \(2 s\) before it starts \(3 s\)/],
    ['start,end,speaker\n0,1,3\n', /line 2: speaker must be 0, 1 or 2, got "3"/],
    ['start,end,speaker\n0;1;2\n', /line 2: expected "start,end,speaker"/],
    ['\n\n', /has no labels/],
  ])('refuses %j with a message naming the line', (text, msg) => {
    expect(() => parseLabels(text, 'labels.txt')).toThrow(LabelError);
    expect(() => parseLabels(text, 'labels.txt')).toThrow(msg);
  });

  it('refuses times past the end of the audio, and says nothing was imported', () => {
    expect(() => parseLabels('1\t2\tP1\n9\t12.5\tP2\n', 'x.txt', 10)).toThrow(
      /x.txt, line 2: ends at 12.50 s, past the end of the audio \(10.00 s\).*Nothing was imported/,
    );
    // within 50 ms of the end is rounding, clipped to the end
    expect(parseLabels('9\t10.04\tP2\n', 'x.txt', 10)).toEqual([{ start: 9, end: 10, who: 1 }]);
  });
});
