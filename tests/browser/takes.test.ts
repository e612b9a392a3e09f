/**
 * Takes: with a generator that takes noise (the bundled one), "Another take" gives another sample of the motion for
 * the same speech and marking; the take is kept with the motion (autosave, reload) and a marking edit regenerates
 * the same take. Screenshot: test-output/browser/editor-take-2.png.
 */
import { describe, expect, it } from 'vitest';
import { app, S, shot, useFreshApp, waitText } from './app-helpers';
import { waitReady } from './harness';

useFreshApp();

/** The arms (the last 18 of each person's 44 channels) of frames 0, 10, … of the shown motion. */
const arms = () =>
  app.page.evaluate(() => {
    const out: number[] = [];
    const n = window.__s2m.state().motionFrames;
    for (let k = 0; k < n; k += 10) {
      const m = window.__s2m.motionAt(k)!;
      for (let p = 0; p < 3; p++) out.push(...m.slice(44 * p + 26, 44 * p + 44));
    }
    return out;
  });

const meanAbs = (a: number[], b: number[]) => a.reduce((s, v, i) => s + Math.abs(v - b[i]), 0) / a.length;

describe('takes (headless Chromium)', () => {
  it('Another take gives other arms for the same marking, is kept on reload, and an edit keeps the take', async () => {
    const page = app.page;
    await page.waitForFunction(() => window.__s2m.state().motionFrames > 0, null, { timeout: 120_000 });
    expect((await S()).take).toBe(0);
    expect(await page.isVisible('#take')).toBe(true);
    expect(await page.textContent('#take')).toBe('Another take (now 1)');
    const first = await arms();
    await page.click('#take');
    await page.waitForFunction(() => window.__s2m.state().take === 1 && !window.__s2m.state().busy);
    await waitText('#status-details', /take 2/);
    const second = await arms();
    const d = meanAbs(first, second);
    console.log(`arms between takes 1 and 2: mean |Δ| ${d.toFixed(2)}°`);
    expect(d).toBeGreaterThan(0.5); // degrees: another sample, not rounding
    expect(d).toBeLessThan(15); // still the same conversation's gestures
    expect(await page.textContent('#take')).toBe('Another take (now 2)');
    await shot('take-2');
    // kept with the motion: a reload restores take 2's motion as it was
    await page.evaluate(() => window.__s2m.flushSave());
    await page.reload();
    await waitReady(page);
    expect((await S()).take).toBe(1);
    expect(meanAbs(await arms(), second)).toBeLessThan(1e-3);
    // the same take again gives the same motion: another take and back is not needed, Generate keeps the take
    await page.click('#generate');
    await page.waitForFunction(() => !window.__s2m.state().busy);
    expect((await S()).take).toBe(1);
    expect(meanAbs(await arms(), second)).toBeLessThan(1e-3);
    expect(app.consoleErrors).toEqual([]);
  });
});
