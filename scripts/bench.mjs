// `npm run bench`: the whole browser pipeline (decode, features, inference,
// post-processing) in headless Chromium for the paper's Table 1 lengths, side
// by side with native onnxruntime (Python) on this machine and the paper's
// totals; then the paper-size preset (an untrained export, for timing) and a
// 60-minute recording's peak memory. The bundled model runs as shipped (float32) and as its int8 dynamic
// quantization (python -m s2m.tools.quantize). Writes docs/bench.json and docs/bench.svg (scripts/bench-report.mjs);
// docs/benchmarks.md's table is pasted from what it prints. A benchmark that prints numbers, not a test.
// --quick: 97.1 s only; --long-only: the 60-minute run only; --overlap-only: the overlap of features and
// inference only (merged into docs/bench.json); --pipeline-only [--runs N] [--model NAME]: the bundled model's (or
// public/models/NAME's) whole pipeline on 214.2 s, N times (5), each stage's median printed (nothing written), to
// compare a change in one session.
import { execFileSync, execSync } from 'node:child_process';
import { copyFileSync, existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { cpus, totalmem } from 'node:os';
import { join } from 'node:path';
import { writeBenchFiles } from './bench-report.mjs';
import { refreshDocs } from './doc-numbers.mjs';
import { ensureChromium, ensureNode, ensureOrtAssets, ensurePython, root, serveAndLaunch } from './setup.mjs';
import { speechWav } from './speech.mjs';

ensureNode();
ensureOrtAssets();
const py = ensurePython();
const chromium = ensureChromium();
const tmp = join(root, 'test-output', 'bench');
mkdirSync(tmp, { recursive: true });
const bundled = JSON.parse(readFileSync(join(root, 'public/models/manifest.json'), 'utf8')).default;
const quick = process.argv.includes('--quick');
const longOnly = process.argv.includes('--long-only'); // only the 60-minute memory run
const overlapOnly = process.argv.includes('--overlap-only'); // only the overlap measure, merged into docs/bench.json
const pipelineOnly = process.argv.includes('--pipeline-only');
const runsArg = process.argv.indexOf('--runs');
const pipelineRuns = runsArg > 0 ? Number(process.argv[runsArg + 1]) : 5;
const modelArg = process.argv.indexOf('--model');
const pipelineModel = modelArg > 0 ? process.argv[modelArg + 1] : bundled;
if (pipelineOnly && !existsSync(join(root, 'public/models', `${pipelineModel}.onnx`))) {
  console.error(
    `--model ${pipelineModel}: public/models/${pipelineModel}.onnx is missing (give a name from public/models/)`,
  );
  process.exit(2);
}
if (!longOnly && !overlapOnly && !pipelineOnly) {
  console.log('› exporting an untrained paper-size generator for timing…');
  execFileSync(py, ['-m', 's2m.model.export', '--preset', 'paper', '--name', 'paper-timing', '--out', tmp], {
    stdio: 'inherit',
    cwd: root,
  });
  console.log('› quantizing the bundled generator to int8 (dynamic, weights only; writes its own metadata)…');
  execFileSync(
    py,
    ['-m', 's2m.tools.quantize', '--model', join('public/models', bundled), '--out', tmp, '--model-only'],
    {
      stdio: ['ignore', 'ignore', 'inherit'],
      cwd: root,
    },
  );
}
const { url, browser, close } = await serveAndLaunch(chromium);

const PAPER = { 97.1: 0.151, 145.1: 0.235, 214.2: 0.355 };
const PAPER_MS = Object.fromEntries(Object.entries(PAPER).map(([s, t]) => [s, t * 1000]));
const lengths = quick ? [97.1] : [97.1, 145.1, 214.2];

// Large inputs are served by the preview server itself (dist/bench-data/): a
// Playwright route with a body of ~100 MB closes the page.
const data = join(root, 'dist', 'bench-data');
mkdirSync(data, { recursive: true });
const int8 = `${bundled}-int8`;
if (!longOnly && !overlapOnly && !pipelineOnly)
  for (const f of ['paper-timing.onnx', 'paper-timing.json', `${int8}.onnx`, `${int8}.json`])
    copyFileSync(join(tmp, f), join(data, f));
const machine = `${cpus().length} CPU cores (${cpus()[0]?.model.trim()}), ${Math.round(totalmem() / 2 ** 30)} GiB, no GPU used; headless Chromium ${browser.version()}`;
const rows = [];

async function browserRun(stem, seconds, onStage = () => {}) {
  const wav = join(data, `${seconds}.wav`);
  if (!existsSync(wav)) writeFileSync(wav, speechWav(seconds));
  const page = await browser.newPage();
  page.on('console', (m) => m.text().startsWith('bench-stage ') && onStage(m.text().split(' ')[1]));
  await page.goto(`${url}bench.html`);
  await page.waitForFunction(() => window.__bench?.pipeline);
  const res = await page.evaluate(([a, m]) => window.__bench.pipeline(a, m), [`${url}bench-data/${seconds}.wav`, stem]);
  await page.close();
  return res;
}

if (pipelineOnly) {
  const keys = ['decodeMs', 'featuresMs', 'inferenceMs', 'postMs', 'totalMs', 'firstPlayableMs'];
  const runs = [];
  console.log(`${pipelineModel}, 214.2 s, ${pipelineRuns} runs, each in a new page:`);
  console.log(`| run | ${keys.join(' | ')} | threads |`);
  console.log(`|---|${keys.map(() => '---').join('|')}|---|`);
  for (let i = 0; i < pipelineRuns; i++) {
    const r = await browserRun(`models/${pipelineModel}`, 214.2);
    runs.push(r);
    console.log(`| ${i + 1} | ${keys.map((k) => r[k].toFixed(0)).join(' | ')} | ${r.threads} |`);
  }
  const median = (k) => runs.map((r) => r[k]).sort((a, b) => a - b)[runs.length >> 1];
  console.log(`| median | ${keys.map((k) => median(k).toFixed(0)).join(' | ')} | |`);
  const stages = ['decodeMs', 'featuresMs', 'inferenceMs', 'postMs'].map(median);
  console.log(
    `total ${median('totalMs').toFixed(0)} ms = ${(median('totalMs') / Math.max(...stages)).toFixed(2)}× the slowest stage's median (${Math.max(...stages).toFixed(0)} ms); paper's GPU desktop 355 ms`,
  );
  await close();
  process.exit(0);
}

function nativeRun(model, secs) {
  return JSON.parse(
    execFileSync(py, ['-m', 's2m.tools.bench', '--model', model, '--seconds', ...secs.map(String)], {
      cwd: root,
      encoding: 'utf8',
    }),
  );
}

for (const [label, stem, model, name, variant] of longOnly || overlapOnly
  ? []
  : [
      [`bundled (${bundled}, float32)`, `models/${bundled}`, join(root, 'public/models', bundled), bundled, 'float32'],
      [`bundled (${bundled}, int8)`, `bench-data/${int8}`, join(tmp, int8), bundled, 'int8'],
      [
        'paper preset (untrained, timing only)',
        'bench-data/paper-timing',
        join(tmp, 'paper-timing'),
        'paper preset',
        'float32',
      ],
    ]) {
  const native = nativeRun(model, lengths);
  console.log(`\n${label}, headless Chromium (onnxruntime-web WASM) vs native onnxruntime, this machine:`);
  console.log(
    '| audio (s) | windows | decode | features | inference | post | total (ms) | paper total | ×paper | first playable | native inference | WASM/native |',
  );
  console.log('|---|---|---|---|---|---|---|---|---|---|---|---|');
  for (let i = 0; i < lengths.length; i++) {
    const s = lengths[i];
    let r;
    try {
      r = await browserRun(stem, s);
    } catch (e) {
      console.log(
        `| ${s} | failed in the browser: ${String(e.message).split('\n')[0]} | | | | | | | | | ${native[i].inference_ms.toFixed(0)} | |`,
      );
      continue;
    }
    const n = native[i];
    rows.push({
      model: name,
      variant,
      audioSeconds: s,
      decodeMs: r.decodeMs,
      featuresMs: r.featuresMs,
      inferenceMs: r.inferenceMs,
      postMs: r.postMs,
      totalMs: r.totalMs,
      firstPlayableMs: r.firstPlayableMs,
      nativeInferenceMs: n.inference_ms,
      paperTotalMs: PAPER[s] * 1000,
    });
    console.log(
      `| ${s} | ${r.windows} | ${r.decodeMs.toFixed(0)} | ${r.featuresMs.toFixed(0)} | ${r.inferenceMs.toFixed(0)} | ${r.postMs.toFixed(0)} | ${r.totalMs.toFixed(0)} | ${(PAPER[s] * 1000).toFixed(0)} | ${(r.totalMs / (PAPER[s] * 1000)).toFixed(2)} | ${r.firstPlayableMs.toFixed(0)} | ${n.inference_ms.toFixed(0)} | ${(r.inferenceMs / n.inference_ms).toFixed(2)} |`,
    );
  }
}
/**
 * Memory of all Chromium processes (browser, renderer and its Workers' threads, GPU, utilities), MiB: the sum of
 * their proportional set sizes (/proc/PID/smaps_rollup), so that pages the processes share (the zygote's, libraries)
 * count once; a sum of resident sizes counts them in every process (a blank page adds ~430 MiB of RSS that way).
 */
function chromiumMiB() {
  try {
    const out = execSync('ps -eo pid=,comm=', { encoding: 'utf8' });
    let kb = 0;
    for (const l of out.split('\n')) {
      const [pid, comm] = l.trim().split(/\s+/);
      if (!pid || !/chrom/i.test(comm ?? '')) continue;
      try {
        const m = readFileSync(`/proc/${pid}/smaps_rollup`, 'utf8').match(/^Pss:\s+(\d+) kB/m);
        kb += m ? Number(m[1]) : 0;
      } catch {} // the process ended meanwhile
    }
    return kb / 1024;
  } catch {
    return NaN;
  }
}

let pythonMs = null;
if (!longOnly && !overlapOnly) {
  // the Python reference a researcher would batch files with: the whole process, startup included
  const s = 214.2;
  const wav = join(data, `${s}.wav`);
  if (!existsSync(wav)) writeFileSync(wav, speechWav(s));
  const labels = join(tmp, 'bench-labels.txt');
  const lines = [];
  for (let t = 0, w = 0; t < s; t += 5, w = (w + 1) % 3) lines.push(`${t}\t${Math.min(s, t + 4.7)}\tP${w + 1}`);
  writeFileSync(labels, `${lines.join('\n')}\n`);
  const t0 = performance.now();
  execFileSync(py, ['-m', 's2m.shared.generate', wav, '--marking', labels, '-o', join(tmp, 'bench-motion.npy')], {
    cwd: root,
    stdio: 'ignore',
  });
  pythonMs = performance.now() - t0;
  console.log(
    `\nPython reference (python -m s2m.shared.generate, native onnxruntime), ${s} s of audio: ${pythonMs.toFixed(0)} ms for the whole process, interpreter start and imports included`,
  );
}

// Overlapping the stages (a streamed pipeline): features and inference alone, then both at once, three times.
let overlap = null;
if (!longOnly) {
  const wav = join(data, '214.2.wav');
  if (!existsSync(wav)) writeFileSync(wav, speechWav(214.2));
  const page = await browser.newPage();
  await page.goto(`${url}bench.html`);
  await page.waitForFunction(() => window.__bench?.overlap);
  const runs = [];
  for (let r = 0; r < 3; r++)
    runs.push(
      await page.evaluate(
        ([a, m]) => window.__bench.overlap(a, m),
        [`${url}bench-data/214.2.wav`, `models/${bundled}`],
      ),
    );
  await page.close();
  const med = (k) => runs.map((x) => x[k]).sort((a, b) => a - b)[1];
  const [f, i] = [med('featuresMs'), med('inferenceMs')];
  const sum = f + i;
  overlap = { featuresMs: f, inferenceMs: i, togetherMs: med('togetherMs'), oneAfterTheOtherMs: sum };
  overlap.slowerAloneMs = Math.max(f, i);
  console.log(
    `\n214.2 s, features and inference at once: ${overlap.togetherMs.toFixed(0)} ms against ${sum.toFixed(0)} ms one after the other (${(overlap.togetherMs / sum).toFixed(2)}×) and ${overlap.slowerAloneMs.toFixed(0)} ms for the slower alone (${(overlap.togetherMs / overlap.slowerAloneMs).toFixed(2)}×); medians of 3`,
  );
}

let long = null;
if (!quick && !overlapOnly) {
  // idle: before the page opens, and with the page open, its model loaded and warm, before the recording is fetched
  // timed alone first: reading every process's memory takes CPU from the 2 cores
  const r = await browserRun(`models/${bundled}`, 3600);
  let peak = 0;
  let appIdle = NaN;
  const idle = chromiumMiB();
  const timer = setInterval(() => (peak = Math.max(peak, chromiumMiB())), 100);
  await browserRun(`models/${bundled}`, 3600, (stage) => {
    if (stage === 'loaded') appIdle = chromiumMiB();
  });
  clearInterval(timer);
  console.log(
    `\n60-minute recording: peak memory of Chromium's processes (PSS) ${peak.toFixed(0)} MiB; ${appIdle.toFixed(0)} MiB with the page open and its model loaded (+${(peak - appIdle).toFixed(0)} MiB for the recording), ${idle.toFixed(0)} MiB before the page opened`,
  );
  console.log(
    `\n60-minute recording: ${r.frames} frames, ${r.windows} windows, ${((r.totalMs / 3600) * 214.2).toFixed(0)} ms per 214.2 s of audio, total ${(r.totalMs / 1000).toFixed(1)} s; motion itself ${((r.frames * 132 * 4) / 2 ** 20).toFixed(0)} MiB, 16 kHz audio ${(((r.frames / 30) * 16000 * 4) / 2 ** 20).toFixed(0)} MiB, the WAV file ${(((r.frames / 30) * 16000 * 2) / 2 ** 20).toFixed(0)} MiB`,
  );
  long = { minutes: 60, totalMs: r.totalMs, idleMiB: idle, appIdleMiB: appIdle, peakMiB: peak, measure: 'PSS' };
}
const benchFile = join(root, 'docs', 'bench.json');
const before = existsSync(benchFile) ? JSON.parse(readFileSync(benchFile, 'utf8')) : {};
if (!longOnly && !quick && !overlapOnly) {
  // the visit timings come from npm run bench:visit: kept
  const visits = Object.fromEntries(Object.entries(before).filter(([k]) => /isit/.test(k)));
  writeBenchFiles(
    root,
    { machine, pythonGenerateMs214: pythonMs, rows, overlap214: overlap, long, ...visits },
    PAPER_MS,
  );
  console.log('\nwrote docs/bench.json and docs/bench.svg');
  refreshDocs();
} else if (overlapOnly) {
  writeFileSync(benchFile, `${JSON.stringify({ ...before, overlap214: overlap }, null, 1)}\n`);
  console.log('\nmerged overlap214 into docs/bench.json');
  refreshDocs();
}
await close();
