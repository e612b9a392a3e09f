// `npm run study -- render FOLDER`: pre-render every clip × condition of a built study to WebM (the participant
// page's stage, camera and avatars, in headless Chromium, in real time) and switch the spec to show the videos.
// The live three.js stages stay the default; the videos are for studies that want identical frames everywhere.
import { spawn } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { chromium as pw } from 'playwright-core';
import { ensureChromium, root } from './setup.mjs';

export async function renderStudy(py, folder) {
  const specPath = join(folder, 'spec.json');
  const spec = JSON.parse(readFileSync(specPath, 'utf8'));
  const port = 20000 + Math.floor(Math.random() * 20000);
  const password = process.env.S2M_STUDY_PASSWORD ?? 'render'; // the render page reads the researcher's spec
  const server = spawn(py, ['-m', 's2m.study', 'serve', folder, '--port', String(port), '--dist', join(root, 'dist')], {
    env: {
      ...process.env,
      PYTHONPATH: join(root, 'export'),
      S2M_STUDY_PASSWORD: password,
    },
    stdio: ['ignore', 'ignore', 'inherit'],
  });
  const base = `http://127.0.0.1:${port}`;
  const browser = await pw.launch({
    executablePath: ensureChromium(),
    args: [
      '--no-sandbox',
      '--use-angle=swiftshader',
      '--enable-unsafe-swiftshader',
      '--disable-background-timer-throttling',
    ],
  });
  try {
    for (let i = 0; i < 200; i++) {
      try {
        if ((await fetch(`${base}/api/study`)).ok) break;
      } catch {}
      await new Promise((r) => setTimeout(r, 100));
    }
    const page = await browser.newPage({
      viewport: { width: 960, height: 600 },
      httpCredentials: { username: 'render', password },
    });
    await page.goto(`${base}/study-render.html`);
    await page.waitForFunction(() => window.__render);
    for (const clip of spec.clips) {
      clip.video = {};
      for (const cond of spec.conditions) {
        const bytes = await page.evaluate(([c, k]) => window.__render(c, k), [clip.id, cond.id]);
        const rel = `stimuli/${clip.id}/${cond.id}.webm`;
        writeFileSync(join(folder, rel), Buffer.from(bytes));
        clip.video[cond.id] = rel;
        console.log(`rendered ${rel} (${(bytes.length / 1e6).toFixed(1)} MB)`);
      }
    }
    spec.stimuli = 'webm';
    writeFileSync(`${specPath}.part`, `${JSON.stringify(spec, null, 1)}\n`);
    const { renameSync } = await import('node:fs');
    renameSync(`${specPath}.part`, specPath);
    console.log(`${specPath}: the participant page now shows the WebM videos (set "stimuli" to "live" for the stages)`);
  } finally {
    await browser.close();
    server.kill();
  }
}

if (import.meta.url === `file://${resolve(process.argv[1] ?? '')}`) {
  console.error('run it as npm run study -- render FOLDER');
  process.exit(2);
}
