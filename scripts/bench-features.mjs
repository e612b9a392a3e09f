// `npm run bench:features`: whole-file feature extraction (F0 by the FFT YIN +
// 32 MFCC by the allocation-free meyda-equal MFCC, as the app's Workers run
// them, on one thread) in headless Chromium for the paper's Table 1 lengths (97.1, 145.1,
// 214.2 s), on speech made from the committed eSpeak NG test utterances.
// Prints a table; a benchmark, not a test (this machine is shared and noisy).

import { ensureChromium, ensureNode, ensureOrtAssets, serveAndLaunch } from './setup.mjs';
import { speechSamples } from './speech.mjs';

ensureNode();
ensureOrtAssets();
const chromium = ensureChromium();
const { url, browser, close } = await serveAndLaunch(chromium);
const page = await browser.newPage();
const lengths = [97.1, 145.1, 214.2];
await page.route('**/bench-audio/*', (route) => {
  const s = Number(route.request().url().split('/').pop());
  route.fulfill({ status: 200, contentType: 'application/octet-stream', body: Buffer.from(speechSamples(s).buffer) });
});
await page.goto(`${url}bench.html`);
await page.waitForFunction(() => window.__bench);
console.log('\nFeature extraction, whole file, headless Chromium (best of 3), this machine:');
console.log(
  '| audio (s) | frames | Workers (ms) | one thread (ms) | ms per s of audio (one thread) | F0 / YIN (ms) | MFCC (ms) | reference YIN (ms) | meyda (ms) | YIN frames sent to the reference |',
);
console.log('|---|---|---|---|---|---|---|---|---|---|');
for (const s of lengths) {
  const r = await page.evaluate((u) => window.__bench.features(u), `${url}bench-audio/${s}`);
  console.log(
    `| ${r.seconds.toFixed(1)} | ${r.frames} | ${r.workersMs.toFixed(0)} (${r.workers}) | ${r.ms.toFixed(0)} | ${(r.ms / r.seconds).toFixed(2)} | ${r.f0Ms.toFixed(0)} | ${r.mfccMs.toFixed(0)} | ${r.f0RefMs.toFixed(0)} | ${r.meydaMs.toFixed(0)} | ${r.yinFallbacks} |`,
  );
}
console.log(
  "\nWorkers = the app's path (WorkerClient.extractFeatures: frames split over that many feature Workers, audio transferred, best of 3); one thread = extractFeatures on the page; F0, MFCC and the references timed alone on the page (best of 3, references once)",
);
console.log('goal: ≤ 150 ms for 214.2 s on 2 cores');
await close();
