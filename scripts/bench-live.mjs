// `npm run bench:live [-- --minutes N]`: live mode in headless Chromium on this machine, the sample's three voices
// sent as a simulated call over loopback WebRTC (web/live.html). Prints, from each speech onset:
//   speaker  → the speaker shown with a pose generated knowing they speak (p50/p95 ms; goal p95 ≤ 250)
//   arrival  → those frames arriving from the Worker (what a hidden tab still has)
//   gaze     → both listeners shown looking at the speaker (goal ≤ 500 ms), and the offline pipeline's own
//              gaze timing on the same labels as its baseline (s2m.shared.generate, no live constraints)
//   arms     → the speaker's arm motion in the 2 s after the onset ÷ the 2 s before (listening)
// in three runs: stage drawn (1280×800), stage hidden (the pipeline without software WebGL: no GPU here), and
// another tab in front; then a long run (N minutes, default 3; `--long-only` runs only it, into
// docs/bench-live-long.json) printing the backlog each 30 s. The CPU share is
// the generator's and VAD's busy time over wall time; the live Worker's share adds its resampling, features and
// faces to the VAD. Writes docs/bench-live.json. A benchmark, not a test.
import { execFileSync } from 'node:child_process';
import { writeFileSync } from 'node:fs';
import { cpus, totalmem } from 'node:os';
import { join } from 'node:path';
import { refreshDocs } from './doc-numbers.mjs';
import { ensureChromium, ensureNode, ensureOrtAssets, ensurePython, root, serveAndLaunch } from './setup.mjs';

ensureNode();
ensureOrtAssets();
const py = ensurePython();
const chromium = ensureChromium();
const arg = (name, d) => {
  const i = process.argv.indexOf(name);
  return i > 0 ? Number(process.argv[i + 1]) : d;
};
const minutes = arg('--minutes', 3);
const { url, browser, close } = await serveAndLaunch(chromium, [
  '--enable-unsafe-swiftshader',
  '--use-angle=swiftshader',
  '--autoplay-policy=no-user-gesture-required',
]);
const machine = `${cpus().length} CPU cores (${cpus()[0]?.model.trim()}), ${Math.round(totalmem() / 2 ** 30)} GiB, no GPU (software WebGL); headless Chromium ${browser.version()}`;
console.log(`machine: ${machine}`);

// One tab for every run, navigated between them (an earlier build once took ~26 s to load a new tab opened after a
// live tab closed; measured again it did not: docs/field-notes.md, "A new tab after a tab that ran live mode").
const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
const page = await context.newPage();

async function run(label, { loops = 2, hidden = false, background = false, every = 0 } = {}) {
  await page.goto(`${url}live.html`, { waitUntil: 'domcontentloaded', timeout: 120_000 });
  if (hidden) await page.evaluate(() => (window.__live.el.style.display = 'none'));
  const call = await page.evaluate((n) => window.__live.startCall(n), loops);
  if (!call) throw new Error(await page.textContent('#error'));
  let other = null;
  if (background) {
    other = await context.newPage();
    await other.goto('about:blank');
    await other.bringToFront();
    console.log(`  the live tab is now ${await page.evaluate(() => document.visibilityState)}`);
  }
  const backlog = [];
  const t0 = Date.now();
  while (Date.now() - t0 < call.seconds * 1000 + 1500) {
    await new Promise((r) => setTimeout(r, every ? every * 1000 : 1000));
    if (every) {
      const s = await page.evaluate(() => window.__live.el.liveSession?.stats());
      if (s) {
        backlog.push({ at: Math.round((Date.now() - t0) / 1000), ...s });
        console.log(
          `  ${label} ${Math.round((Date.now() - t0) / 1000)} s: lag p95 ${s.lagFramesP95.toFixed(1)} frames, ` +
            `generator p50 ${s.generateMsP50.toFixed(0)} ms, CPU ${(100 * s.cpuShare).toFixed(0)} % of a core (live Worker ${(100 * s.workerShare).toFixed(0)} %), skipped ${s.dropped}`,
        );
      }
    }
  }
  if (other) {
    await page.bringToFront();
    await other.close();
  }
  const stats = await page.evaluate(() => window.__live.el.liveSession?.stats());
  const warmMs = await page.evaluate(() => window.__live.el.liveSession?.warmMs);
  const r = await page.evaluate(() => window.__live.latency());
  await page.evaluate(() => window.__live.stop());
  const f = (q) => (q.n ? `p50 ${q.p50.toFixed(0)} / p95 ${q.p95.toFixed(0)} ms (n ${q.n})` : 'none');
  console.log(
    `${label}: mouth ${f(r.mouth)}; speaker ${f(r.speaker)}; arrival ${f(r.arrival)}; gaze ${f(r.gaze)}; arms after/before p50 ${r.armRatio.p50?.toFixed(1)}; ` +
      `${r.animationFps.toFixed(0)} frames drawn per s; generator p50 ${stats?.generateMsP50.toFixed(0)} ms, CPU ${(100 * (stats?.cpuShare ?? 0)).toFixed(0)} % of a core (live Worker ${(100 * (stats?.workerShare ?? 0)).toFixed(0)} %), delay ${(((stats?.delayFrames ?? 0) / 30) * 1000).toFixed(0)} ms; ${stats?.retracted ?? 0} energy onsets retracted`,
  );
  const w = (xs) => (xs?.length ? `${xs.map((x) => x.toFixed(0)).join(', ')} ms` : 'none');
  console.log(`  each onset: speaker ${w(r.speaker.each)}; arrival ${w(r.arrival.each)}; gaze ${w(r.gaze.each)}`);
  console.log(`  warm-up before the capture: generator ${w(warmMs?.generator)}; VAD ${w(warmMs?.vad)}`);
  return { label, ...r, stats, warmMs, backlog };
}

// The offline pipeline's gaze timing on the same labels: the baseline for the listeners' turn.
const offline = JSON.parse(
  execFileSync(
    py,
    ['-m', 's2m.tools.live_baseline', 'public/samples/conversation.ogg', 'public/samples/conversation.txt'],
    {
      cwd: root,
      encoding: 'utf8',
    },
  ),
);
console.log(
  `offline (s2m.shared.generate, whole recording, exact labels): listeners both look at the speaker after ${offline.gazeMs.map((x) => x.toFixed(0)).join(', ')} ms`,
);

const out = process.argv.includes('--long-only') ? 'docs/bench-live-long.json' : 'docs/bench-live.json';
const runs = [];
// `--only drawn,hidden,background,long` (any of them, in that order, repeats allowed): those runs, printed, not
// written (a quicker look at one condition)
const only = process.argv.includes('--only') ? process.argv[process.argv.indexOf('--only') + 1].split(',') : null;
const kinds = {
  drawn: () => run('stage drawn'),
  hidden: () => run('stage hidden', { hidden: true }),
  // Another tab brought to front: headless Chromium keeps `document.visibilityState` "visible" but gives this tab
  // about one animation frame a second; live mode's frames still arrive (the worklet feeds the Worker directly).
  background: () => run('another tab in front', { background: true }),
  long: () => run(`long (${minutes} min)`, { loops: Math.ceil((minutes * 60) / 34.6), hidden: true, every: 30 }),
};
const plan = only ?? (process.argv.includes('--long-only') ? ['long'] : ['drawn', 'hidden', 'background', 'long']);
for (const k of plan) {
  if (!kinds[k]) throw new Error(`--only: unknown run "${k}" (one of ${Object.keys(kinds).join(', ')})`);
  runs.push(await kinds[k]());
}
await close();
if (!only) {
  writeFileSync(join(root, out), `${JSON.stringify({ machine, offline, runs }, null, 1)}\n`);
  refreshDocs();
  console.log(`wrote ${out}`);
}
