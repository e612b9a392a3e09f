// The numbers of README.md and docs/benchmarks.md, rendered from the files that measured them: the evaluation on
// the held-out synthetic test split (docs/results/metrics.json, `npm run evaluate`) and the benchmarks
// (docs/bench.json, `npm run bench` and `npm run bench:visit`; docs/bench-live.json, `npm run bench:live`;
// docs/bench-stage.json, `npm run bench:stage`). Each block sits between `<!-- numbers:NAME -->` and
// `<!-- /numbers:NAME -->` in its document; the text around the blocks holds no measured number.
//   node scripts/doc-numbers.mjs           check: exit 1 and say which block differs
//   node scripts/doc-numbers.mjs --write   rewrite the blocks from the files
import { readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { benchBlocks } from './bench-numbers.mjs';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const read = (p) => JSON.parse(readFileSync(join(root, p), 'utf8'));
const f = (x, d) => (x === null || x === undefined ? '—' : x.toFixed(d));
const per = (xs, d) => xs.map((x) => f(x, d)).join(' / ');
const ms = (x) => Math.round(x).toLocaleString('en-US');

/** The bundled model and its comparisons on the held-out test split. */
function modelBlock(m) {
  const rows = [
    ['ground truth', m.ground_truth],
    [`**bundled \`${m.first}\`**`, m.methods[m.first]],
    ...Object.keys(m.methods)
      .filter((k) => k !== m.first && !k.startsWith('baseline:') && !k.includes('before'))
      .map((k) => [k, m.methods[k]]),
    ['random real clip, same marking', m.methods['baseline: random clip, same marking']],
  ];
  const head =
    "| | speaking arms' median speed², P1 / P2 / P3 | pose std (deg) | speech–arm correlation (chance) | BeatAlign (chance) | gaze at speaker |\n|---|---|---|---|---|---|";
  const body = rows.map(
    ([name, r]) =>
      `| ${name} | ${per(r.arms_speed2_per, 1)} | ${per(r.arms_pose_std_per, 1)} | ${f(r.speech_corr, 3)} (${f(r.speech_corr_chance, 3)}) | ${f(r.beat_align, 3)} (${f(r.beat_align_chance, 3)}) | ${f(r.gaze_at_speaker, 3)} |`,
  );
  const minutes = m.test_frames / 30 / 60;
  return [
    `On the held-out synthetic test split (${minutes.toFixed(1)} min of ${m.sessions} sessions, never used for training or selection), take 0:`,
    '',
    head,
    ...body,
  ].join('\n');
}

/** Speed and live latency on this kind of machine. */
function speedBlock(bench, live) {
  const run = (label) => live.runs.find((r) => r.label === label);
  const hidden = run('stage hidden');
  const long = run('long (3 min)');
  const pipe = bench.rows.find(
    (r) => r.model === bench.rows[0].model && r.variant === 'float32' && r.audioSeconds > 200,
  );
  const pp = (x) => `${ms(x.p50)} / ${ms(x.p95)} ms`;
  return [
    `Measured on ${live.machine}:`,
    '',
    '| | |',
    '|---|---|',
    `| live: speech onset → the speaker shown speaking, p50 / p95 (\`npm run bench:live\`, stage hidden) | ${pp(hidden.speaker)} (3 min: ${pp(long.speaker)}) |`,
    `| live: onset → both listeners look at the new speaker, p50 / p95 (goal ≤ 500 ms) | ${pp(hidden.gaze)} (3 min: ${pp(long.gaze)}) |`,
    `| live: onset → the speaker's mouth open, p50 / p95 | ${pp(hidden.mouth)} |`,
    `| live: the speaker's arms in the 2 s after their onset ÷ the 2 s before (p50) | ${f(hidden.armRatio.p50, 1)}× |`,
    `| live: generator and voice activity, share of one core (three streams) | ${Math.round(100 * hidden.stats.cpuShare)} % |`,
    `| first visit → the sample playable (\`npm run bench:visit\`) | ${ms(bench.firstVisitMs)} ms |`,
    `| repeat visit → your work playable | ${ms(bench.repeatVisitMs)} ms |`,
    `| ${pipe.audioSeconds} s of audio → all its motion (\`npm run bench\`; the paper reports ${ms(pipe.paperTotalMs)} ms) | ${ms(pipe.totalMs)} ms |`,
  ].join('\n');
}

export function blocks() {
  return {
    model: modelBlock(read('docs/results/metrics.json')),
    speed: speedBlock(read('docs/bench.json'), read('docs/bench-live.json')),
  };
}

/** Each document's blocks: README.md's above, docs/benchmarks.md's from scripts/bench-numbers.mjs. */
export function documents() {
  return { 'README.md': blocks(), 'docs/benchmarks.md': benchBlocks(read) };
}

/** `text` with every block replaced by its rendering; throws when a block's markers are missing. */
export function render(text, rendered = blocks(), doc = 'README.md') {
  let out = text;
  for (const [name, body] of Object.entries(rendered)) {
    const re = new RegExp(`(<!-- numbers:${name} -->)[\\s\\S]*?(<!-- /numbers:${name} -->)`);
    if (!re.test(out)) throw new Error(`${doc} has no <!-- numbers:${name} --> … <!-- /numbers:${name} --> block`);
    out = out.replace(re, (_, a, b) => `${a}\n${body}\n${b}`);
  }
  return out;
}

/** Rewrites every document's blocks from the files (the benchmarks call it after writing theirs). */
export function refreshDocs() {
  for (const [doc, rendered] of Object.entries(documents())) {
    const path = join(root, doc);
    const text = readFileSync(path, 'utf8');
    const fresh = render(text, rendered, doc);
    if (fresh !== text) {
      writeFileSync(path, fresh);
      console.log(`${doc}: its numbers updated from the measurements`);
    }
  }
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  if (process.argv.includes('--write')) refreshDocs();
  else {
    const stale = Object.entries(documents()).filter(
      ([doc, rendered]) =>
        render(readFileSync(join(root, doc), 'utf8'), rendered, doc) !== readFileSync(join(root, doc), 'utf8'),
    );
    for (const [doc] of stale)
      console.error(`${doc}: a numbers block differs from the measurements; run node scripts/doc-numbers.mjs --write`);
    if (stale.length) process.exit(1);
  }
}
