/**
 * The README's numbers are the measurements' own: each block between `<!-- numbers:NAME -->` markers is what
 * scripts/doc-numbers.mjs renders from docs/results/metrics.json, docs/bench.json and docs/bench-live.json.
 */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
// @ts-expect-error: a plain ES module of the project's scripts, without types
import { blocks, documents, render } from '../../scripts/doc-numbers.mjs';

const readme = readFileSync('README.md', 'utf8');

describe('the README', () => {
  it('shows exactly the numbers the evaluation and the benchmarks wrote', () => {
    expect(render(readme)).toBe(readme);
  });

  it('would show a changed measurement (the check is not vacuous)', () => {
    const b = blocks() as Record<string, string>;
    const changed = render(readme, { ...b, speed: b.speed.replace(/\d[\d,]* ms \|$/m, '1 ms |') });
    expect(changed).not.toBe(readme);
  });

  it('is short and has no history in it', () => {
    const lines = readme.trimEnd().split('\n');
    expect(lines.length).toBeLessThanOrEqual(120);
    expect(readme).not.toMatch(/\|\s*now\s*\|\s*before\s*\|/i); // no "now | before" tables
    expect(readme).not.toMatch(/\(before [^)]*\d/); // no "(before …: 400 ms)" asides
    expect(readme).not.toMatch(/\*{3,}|\\\*\\\*/); // no footnote markers
  });
});

describe('docs/benchmarks.md', () => {
  const path = 'docs/benchmarks.md';
  const text = readFileSync(path, 'utf8');
  const rendered = (documents() as Record<string, Record<string, string>>)[path];

  it('shows exactly the numbers the benchmarks wrote, goals and verdicts included', () => {
    expect(render(text, rendered, path)).toBe(text);
    expect(rendered.goals).toMatch(/\| (met|\*\*not met\*\*) \|$/m);
  });

  it('would show a changed measurement (the check is not vacuous)', () => {
    const changed = render(text, { ...rendered, visit: rendered.visit.replace(/\*\*[\d,]+\*\*/, '**1**') }, path);
    expect(changed).not.toBe(text);
  });

  it('holds no measured number outside its blocks and no history', () => {
    const prose = text.replace(/<!-- numbers:(\w+) -->[\s\S]*?<!-- \/numbers:\1 -->/g, '');
    expect(prose).not.toMatch(/\d[\d,.]*\s?(ms|MiB|frames\/s|×)(?![\w-])/); // timings and ratios live in the blocks
    expect(prose).not.toMatch(/\bthe run before\b|\bbefore:|\(before\b/i);
  });
});
