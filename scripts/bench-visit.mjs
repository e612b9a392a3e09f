// `npm run bench:visit`: how long a visitor waits. A first visit in a new headless Chromium context (empty HTTP cache
// and storage) until the sample is playable (its audio loaded and its first motion shown) and until all of its motion
// is generated; then a repeat visit (a reload in the same context: HTTP cache warm, the work restored from the
// autosave). Three rounds, the app as `npm start` serves it (the built app, vite preview with its cache headers).
// Prints each and the medians; merges firstVisitMs / repeatVisitMs into docs/bench.json. A benchmark, not a test.
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { cpus } from 'node:os';
import { join } from 'node:path';
import { refreshDocs } from './doc-numbers.mjs';
import { ensureChromium, ensureNode, ensureOrtAssets, root, serveAndLaunch } from './setup.mjs';

ensureNode();
ensureOrtAssets();
const { url, browser, close } = await serveAndLaunch(ensureChromium());

/** ms from navigation start until the page is playable, and until it is ready (everything generated). */
async function visit(page, reload) {
  if (reload) await page.reload({ waitUntil: 'commit' });
  else await page.goto(url, { waitUntil: 'commit' });
  // each condition's time as the page first saw it (not when this process next heard back: the main thread may be busy)
  const seen = async (cond) => (await page.waitForFunction(cond, null, { timeout: 120_000, polling: 10 })).jsonValue();
  const playable = await seen(() =>
    (window.__s2m?.state().motionFrames ?? 0) > 0 && !document.getElementById('play').disabled ? performance.now() : 0,
  );
  const ready = await seen(() => (document.body.dataset.ready === 'true' ? performance.now() : 0));
  // where the time went: the app's own marks (s2m:…) and the page's DOMContentLoaded (the model and the WASM are
  // fetched in Workers, whose timings the page does not see: the model-ready mark covers them)
  const steps = await page.evaluate(() => {
    const at = {};
    for (const m of performance.getEntriesByType('mark'))
      if (m.name.startsWith('s2m:')) at[m.name.slice(4)] ??= m.startTime;
    const nav = performance.getEntriesByType('navigation')[0];
    if (nav) at['dom-content-loaded'] = nav.domContentLoadedEventEnd;
    return at;
  });
  return { playable, ready, steps };
}

const first = [];
const rounds = process.argv.includes('--once') ? 1 : 3;
const repeat = [];
for (let r = 0; r < rounds; r++) {
  const context = await browser.newContext();
  const page = await context.newPage();
  first.push(await visit(page, false));
  await page.waitForTimeout(1500); // let the autosave land
  repeat.push(await visit(page, true));
  await context.close();
  const f = (v) => `playable ${v.playable.toFixed(0)} ms, generated ${v.ready.toFixed(0)} ms`;
  console.log(`round ${r + 1}: first visit ${f(first[r])}; repeat visit ${f(repeat[r])}`);
}
await close();
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
/** Each step's median time (ms from navigation start), in the order they happen. */
function breakdown(visits) {
  const names = [...new Set(visits.flatMap((v) => Object.keys(v.steps)))];
  // a step some visits lack (none here, but a failed autosave would) is the median of those that have it
  const m = Object.fromEntries(
    names.map((n) => [n, Math.round(median(visits.map((v) => v.steps[n]).filter((x) => x !== undefined)))]),
  );
  return Object.fromEntries(Object.entries(m).sort((a, b) => a[1] - b[1]));
}
for (const [label, visits] of [
  ['first visit', first],
  ['repeat visit', repeat],
])
  console.log(
    `${label}, median ms from navigation: ${Object.entries(breakdown(visits))
      .map(([n, t]) => `${n} ${t}`)
      .join(', ')}`,
  );
const out = {
  firstVisitMs: Math.round(median(first.map((v) => v.playable))),
  firstVisitGeneratedMs: Math.round(median(first.map((v) => v.ready))),
  repeatVisitMs: Math.round(median(repeat.map((v) => v.playable))),
  repeatVisitGeneratedMs: Math.round(median(repeat.map((v) => v.ready))),
  firstVisitSteps: breakdown(first),
  repeatVisitSteps: breakdown(repeat),
  visitMachine: `${cpus().length} CPU cores (${cpus()[0]?.model.trim()}); headless Chromium ${browser.version()}`,
};
console.log(
  `median: first visit playable after ${out.firstVisitMs} ms (goal ≤ 3000), repeat visit ${out.repeatVisitMs} ms (goal ≤ 1000)`,
);
const file = join(root, 'docs', 'bench.json');
const bench = existsSync(file) ? JSON.parse(readFileSync(file, 'utf8')) : {};
writeFileSync(file, `${JSON.stringify({ ...bench, ...out }, null, 1)}\n`);
console.log('merged into docs/bench.json');
refreshDocs();
