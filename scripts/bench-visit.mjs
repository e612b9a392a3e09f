// `npm run bench:visit`: how long a visitor waits. A first visit in a new headless Chromium context (empty HTTP cache
// and storage) until the sample is playable (its audio loaded and its first motion shown) and until all of its motion
// is generated; then a repeat visit (a reload in the same context: HTTP cache warm, the work restored from the
// autosave). Three rounds, the app as `npm start` serves it (the built app, vite preview with its cache headers).
// Prints each and the medians; merges firstVisitMs / repeatVisitMs into docs/bench.json. A benchmark, not a test.
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { cpus } from 'node:os';
import { join } from 'node:path';
import { ensureChromium, ensureNode, ensureOrtAssets, root, serveAndLaunch } from './setup.mjs';

ensureNode();
ensureOrtAssets();
const { url, browser, close } = await serveAndLaunch(ensureChromium());

/** ms from navigation start until the page is playable, and until it is ready (everything generated). */
async function visit(page, reload) {
  if (reload) await page.reload({ waitUntil: 'commit' });
  else await page.goto(url, { waitUntil: 'commit' });
  await page.waitForFunction(
    () => (window.__s2m?.state().motionFrames ?? 0) > 0 && !document.getElementById('play').disabled,
    null,
    { timeout: 120_000, polling: 10 },
  );
  const playable = await page.evaluate(() => performance.now());
  await page.waitForFunction(() => document.body.dataset.ready === 'true', null, { timeout: 120_000, polling: 10 });
  const ready = await page.evaluate(() => performance.now());
  return { playable, ready };
}

const first = [];
const repeat = [];
for (let r = 0; r < 3; r++) {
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
const out = {
  firstVisitMs: Math.round(median(first.map((v) => v.playable))),
  firstVisitGeneratedMs: Math.round(median(first.map((v) => v.ready))),
  repeatVisitMs: Math.round(median(repeat.map((v) => v.playable))),
  repeatVisitGeneratedMs: Math.round(median(repeat.map((v) => v.ready))),
  visitMachine: `${cpus().length} CPU cores (${cpus()[0]?.model.trim()}); headless Chromium ${browser.version()}`,
};
console.log(
  `median: first visit playable after ${out.firstVisitMs} ms (goal ≤ 3000), repeat visit ${out.repeatVisitMs} ms (goal ≤ 1000)`,
);
const file = join(root, 'docs', 'bench.json');
const bench = existsSync(file) ? JSON.parse(readFileSync(file, 'utf8')) : {};
writeFileSync(file, `${JSON.stringify({ ...bench, ...out }, null, 1)}\n`);
console.log('merged into docs/bench.json');
