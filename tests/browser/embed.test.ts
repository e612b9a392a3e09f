/** The embedding example (web/embed.html) works as documented in docs/api.md. */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, beforeAll, expect, it } from 'vitest';
import { type App, OUT, openApp } from './harness';

let app: App;
beforeAll(async () => {
  app = await openApp('embed.html');
});
afterAll(async () => app?.close());

it('generates motion for the sample and animates the stage with the audio', async () => {
  await app.page.waitForFunction(() => (window.__embed?.frames ?? 0) > 0, null, { timeout: 120_000 });
  const { default: model } = JSON.parse(readFileSync('public/models/manifest.json', 'utf8')) as { default: string };
  const { seconds } = JSON.parse(readFileSync('public/samples/sample.json', 'utf8')) as { seconds: number };
  const m = /^(\d+) frames of motion from (\S+) \(trained\)/.exec((await app.page.textContent('#status')) ?? '');
  expect(m?.[2]).toBe(model);
  expect(Math.abs(Number(m?.[1]) - seconds * 30)).toBeLessThanOrEqual(1.5); // one frame per 1/30 s of the sample

  const pixels = (t: number) =>
    app.page.evaluate((t) => {
      window.__embed!.stage.render(t);
      return (document.getElementById('stage') as HTMLCanvasElement).toDataURL();
    }, t);
  expect(await pixels(2)).not.toBe(await pixels(12));
  await app.page.screenshot({ path: join(OUT, 'embed.png') });
  expect(app.consoleErrors, app.consoleErrors.join('\n')).toEqual([]);
});
