// `npm run shots -- AUDIO LABELS [--out folder] [--every 0.5] [--from 0] [--to 10] [--camera overview]`:
// what a viewer sees. Opens the built app (dist/) in headless Chromium, loads the recording and its labels as a
// user would (Open audio, Import labels), generates the motion with the bundled model, and writes the stage at
// regular times as PNGs plus one contact sheet (sheet.png: the frames side by side, time and speaker on each).
// Judging motion from numbers alone can be fooled by a still model; this shows it.
import { mkdirSync, readFileSync } from 'node:fs';
import { basename, join, resolve } from 'node:path';
import { parseArgs } from 'node:util';
import { chromium } from 'playwright-core';
import { preview } from 'vite';
import { ensureChromium, ensureNode, run } from './setup.mjs';

const { values, positionals } = parseArgs({
  allowPositionals: true,
  options: {
    out: { type: 'string', default: 'test-output/shots' },
    every: { type: 'string', default: '0.5' },
    from: { type: 'string', default: '0' },
    to: { type: 'string', default: '12' },
    camera: { type: 'string', default: 'overview' },
  },
});
if (positionals.length !== 2) {
  console.error('usage: npm run shots -- AUDIO LABELS [--out folder] [--every s] [--from s] [--to s] [--camera name]');
  process.exit(2);
}
ensureNode();
const exe = ensureChromium();
run('npm', ['run', 'build', '--silent']);
const [audio, labels] = positionals.map((p) => resolve(p));
const out = resolve(values.out);
mkdirSync(out, { recursive: true });

const server = await preview({ configFile: 'vite.config.ts', preview: { port: 0 }, logLevel: 'warn' });
const browser = await chromium.launch({
  executablePath: exe,
  args: ['--enable-unsafe-swiftshader', '--autoplay-policy=no-user-gesture-required', '--no-first-run'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  await page.goto(server.resolvedUrls.local[0]);
  await page.waitForFunction(() => document.body.dataset.ready === 'true', null, { timeout: 180_000 });
  await page.setInputFiles('#file', { name: basename(audio), mimeType: 'audio/wav', buffer: readFileSync(audio) });
  await page.waitForFunction((n) => window.__s2m.state().audio === n, basename(audio), { timeout: 60_000 });
  await page.setInputFiles('#labels', labels);
  await page.waitForFunction(() => window.__s2m.state().segments.length > 0, null, { timeout: 30_000 });
  await page.click('#generate');
  await page.waitForFunction(() => window.__s2m.state().motionFrames > 0 && !window.__s2m.state().busy, null, {
    timeout: 180_000,
  });
  await page.click(`[data-cam="${values.camera}"]`).catch(() => {});
  const segs = await page.evaluate(() => window.__s2m.state().segments);
  const files = [];
  for (let t = Number(values.from); t <= Number(values.to) + 1e-9; t += Number(values.every)) {
    // seek as a viewer would: the page's frame loop draws the stage at the player's time
    await page.evaluate(async (x) => {
      const player = document.getElementById('player');
      await new Promise((ok) => {
        player.addEventListener('seeked', ok, { once: true });
        player.currentTime = x;
      });
      await new Promise((ok) => requestAnimationFrame(() => requestAnimationFrame(ok)));
    }, t);
    const who = segs.find((s) => s.start <= t && t < s.end)?.who;
    const file = join(out, `t${t.toFixed(2).padStart(6, '0')}.png`);
    await page.locator('canvas').first().screenshot({ path: file });
    files.push({ file, label: `${t.toFixed(1)} s · ${who === undefined ? 'nobody' : `P${who + 1}`} speaks` });
  }
  // contact sheet: the frames in a grid, drawn by the page itself
  const sheet = await page.evaluate(
    async (items) => {
      const imgs = await Promise.all(
        items.map(
          ({ data }) =>
            new Promise((ok) => {
              const im = new Image();
              im.onload = () => ok(im);
              im.src = `data:image/png;base64,${data}`;
            }),
        ),
      );
      const w = 320;
      const h = Math.round((imgs[0].height / imgs[0].width) * w);
      const cols = 4;
      const c = document.createElement('canvas');
      c.width = cols * w;
      c.height = Math.ceil(imgs.length / cols) * h;
      const g = c.getContext('2d');
      imgs.forEach((im, i) => {
        g.drawImage(im, (i % cols) * w, Math.floor(i / cols) * h, w, h);
        g.fillStyle = 'rgba(0,0,0,0.6)';
        g.fillRect((i % cols) * w, Math.floor(i / cols) * h, w, 22);
        g.fillStyle = '#fff';
        g.font = '14px sans-serif';
        g.fillText(items[i].label, (i % cols) * w + 6, Math.floor(i / cols) * h + 16);
      });
      return c.toDataURL('image/png').split(',')[1];
    },
    files.map((f) => ({ data: readFileSync(f.file).toString('base64'), label: f.label })),
  );
  const { writeFileSync } = await import('node:fs');
  writeFileSync(join(out, 'sheet.png'), Buffer.from(sheet, 'base64'));
  console.log(`wrote ${files.length} frames and ${join(out, 'sheet.png')}`);
} finally {
  await browser.close();
  await new Promise((r) => server.httpServer.close(r));
}
