// `npm run bench:stage`: what the animated faces cost the stage. Opens the built app in headless Chromium at
// 1280×720, plays the sample conversation, and counts the frames the stage draws per second over 4 s windows,
// alternating faces shown (mouths, lids and brows on every avatar, driven every frame) and hidden (the stage as it
// was before the faces), three times each. Prints both rates, their ratio and the machine and renderer; writes
// docs/bench-stage.json. A benchmark, not a test: the machine is shared and noisy.
import { writeFileSync } from 'node:fs';
import { cpus, totalmem } from 'node:os';
import { join } from 'node:path';
import { ensureChromium, ensureNode, ensureOrtAssets, root, serveAndLaunch } from './setup.mjs';

ensureNode();
ensureOrtAssets();
const chromium = ensureChromium();
const { url, browser, close } = await serveAndLaunch(chromium, [
  '--enable-unsafe-swiftshader',
  '--use-angle=swiftshader',
  '--autoplay-policy=no-user-gesture-required',
]);
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  await page.goto(url, { waitUntil: 'domcontentloaded', timeout: 120_000 });
  await page.waitForFunction(() => window.__s2m?.state().motionFrames > 0, null, { timeout: 180_000 });
  const renderer = await page.evaluate(() => {
    const gl = window.__s2m.stage.renderer.getContext();
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    return String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
  });
  const rate = (faces) =>
    page.evaluate(async (on) => {
      const h = window.__s2m;
      h.stage.scene.traverse((o) => {
        if (o.name === 'face') o.visible = on;
      });
      const player = document.getElementById('player');
      if (player.paused) await player.play();
      const f0 = h.state().draws;
      const t0 = performance.now();
      await new Promise((r) => setTimeout(r, 4000));
      return ((h.state().draws - f0) * 1000) / (performance.now() - t0);
    }, faces);
  const shown = [];
  const hidden = [];
  for (let i = 0; i < 3; i++) {
    hidden.push(await rate(false));
    shown.push(await rate(true));
  }
  const mean = (xs) => xs.reduce((s, x) => s + x, 0) / xs.length;
  const out = {
    machine: `${cpus().length} CPU cores (${cpus()[0]?.model.trim()}), ${Math.round(totalmem() / 2 ** 30)} GiB; headless Chromium ${browser.version()}`,
    renderer,
    viewport: '1280×720',
    framesPerSecond: { facesShown: mean(shown), facesHidden: mean(hidden), runs: { shown, hidden } },
    ratio: mean(shown) / mean(hidden),
  };
  console.log(`machine: ${out.machine}; renderer: ${renderer}`);
  console.log(
    `stage frames drawn per second, faces shown ${mean(shown).toFixed(1)} vs hidden ${mean(hidden).toFixed(1)} (ratio ${out.ratio.toFixed(2)}; runs ${shown.map((x) => x.toFixed(1)).join(', ')} vs ${hidden.map((x) => x.toFixed(1)).join(', ')})`,
  );
  writeFileSync(join(root, 'docs', 'bench-stage.json'), `${JSON.stringify(out, null, 1)}\n`);
} finally {
  await close();
}
