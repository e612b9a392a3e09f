/**
 * The speaker timeline with the keyboard alone, in headless Chromium, on a page
 * of its own (the Timeline class bundled by Vite, no app around it): Tab and
 * Shift+Tab walk the segments and then let focus leave, Escape deselects and
 * then leaves, S toggles snapping and says so (`onSnap`).
 */
import { type Browser, chromium, type Page } from 'playwright-core';
import { build, type Rolldown } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { TIMELINE_LAYOUT } from '../../src/timeline/view';
import { chromiumPath } from './harness';

let browser: Browser;
let code = '';

beforeAll(async () => {
  const out = (await build({
    configFile: false,
    logLevel: 'warn',
    build: {
      write: false,
      minify: false,
      lib: { entry: 'src/timeline/timeline.ts', formats: ['iife'], name: 'TL', fileName: 'tl' },
    },
  })) as Rolldown.RolldownOutput[] | Rolldown.RolldownOutput;
  const outputs = Array.isArray(out) ? out : [out];
  const chunk = outputs.flatMap((o) => o.output).find((c) => c.type === 'chunk');
  if (chunk?.type !== 'chunk') throw new Error('Vite produced no bundle of src/timeline/timeline.ts');
  code = chunk.code;
  browser = await chromium.launch({ executablePath: chromiumPath(), args: ['--no-sandbox', '--disable-gpu'] });
});

afterAll(async () => {
  await browser?.close();
});

/** A fresh page: a button, the timeline (10 s of silence, three segments), a button. */
async function openPage(): Promise<Page> {
  const page = await browser.newPage();
  await page.setContent(
    '<button id="before">before</button><canvas id="tl" width="800"></canvas><button id="after">after</button>',
  );
  await page.addScriptTag({ content: code });
  await page.evaluate(() => {
    const w = window as unknown as {
      TL: { Timeline: new (c: HTMLCanvasElement, o: object) => unknown };
      tl: unknown;
      snapCalls: boolean[];
    };
    w.snapCalls = [];
    const tl = new w.TL.Timeline(document.getElementById('tl') as HTMLCanvasElement, {
      colors: [0xff0000, 0x00ff00, 0x0000ff],
      onChange: () => {},
      onSeek: () => {},
      onLoop: () => {},
      onSnap: (on: boolean) => w.snapCalls.push(on),
      clock: () => ({ time: 0, playing: false }),
    }) as {
      setAudio(m: Float32Array, d: number): void;
      setSegments(s: { start: number; end: number; who: number }[]): void;
    };
    tl.setAudio(new Float32Array(16000 * 10), 10);
    tl.setSegments([
      { start: 1, end: 2, who: 0 },
      { start: 3, end: 4, who: 1 },
      { start: 5, end: 6, who: 2 },
    ]);
    w.tl = tl;
  });
  return page;
}

const focused = (page: Page) => page.evaluate(() => document.activeElement?.id ?? '');
const selected = (page: Page) =>
  page.evaluate(() => (window as unknown as { tl: { editor: { selected: number } } }).tl.editor.selected);

describe('timeline keyboard (headless Chromium)', () => {
  it('Tab walks the segments, then focus moves on to the next control', async () => {
    const page = await openPage();
    await page.focus('#before');
    await page.keyboard.press('Tab');
    expect(await focused(page)).toBe('tl');
    expect(await selected(page)).toBe(-1);
    for (const i of [0, 1, 2]) {
      await page.keyboard.press('Tab');
      expect(await focused(page)).toBe('tl');
      expect(await selected(page)).toBe(i);
    }
    await page.keyboard.press('Tab');
    expect(await focused(page)).toBe('after');
    await page.close();
  });

  it('Shift+Tab walks them backwards, then focus moves to the previous control', async () => {
    const page = await openPage();
    await page.focus('#after');
    await page.keyboard.press('Shift+Tab');
    expect(await focused(page)).toBe('tl');
    for (const i of [2, 1, 0]) {
      await page.keyboard.press('Shift+Tab');
      expect(await selected(page)).toBe(i);
    }
    await page.keyboard.press('Shift+Tab');
    expect(await focused(page)).toBe('before');
    await page.close();
  });

  it('Escape deselects; a second Escape leaves the timeline, and Tab goes on from there', async () => {
    const page = await openPage();
    await page.focus('#tl');
    await page.keyboard.press('Tab');
    await page.keyboard.press('Tab');
    expect(await selected(page)).toBe(1);
    await page.keyboard.press('Escape');
    expect(await selected(page)).toBe(-1);
    expect(await focused(page)).toBe('tl');
    await page.keyboard.press('Escape');
    expect(await focused(page)).not.toBe('tl');
    await page.keyboard.press('Tab');
    expect(await focused(page)).toBe('after');
    await page.close();
  });

  it('with no segments, Tab passes straight through', async () => {
    const page = await openPage();
    await page.evaluate(() => (window as unknown as { tl: { setSegments(s: unknown[]): void } }).tl.setSegments([]));
    await page.focus('#before');
    await page.keyboard.press('Tab');
    expect(await focused(page)).toBe('tl');
    await page.keyboard.press('Tab');
    expect(await focused(page)).toBe('after');
    await page.close();
  });

  it('the mouse still creates and moves segments (the split kept the pointer handling)', async () => {
    const page = await openPage();
    const errors: string[] = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.evaluate(() => (window as unknown as { tl: { setSegments(s: unknown[]): void } }).tl.setSegments([]));
    const box = await page.locator('#tl').boundingBox();
    if (!box) throw new Error('no timeline box');
    const { labelWidth, waveHeight, laneHeight } = TIMELINE_LAYOUT;
    const at = (t: number, lane: number) => ({
      x: box.x + labelWidth + (t / 10) * (box.width - labelWidth),
      y: box.y + waveHeight + lane * laneHeight + laneHeight / 2,
    });
    const drag = async (a: { x: number; y: number }, b: { x: number; y: number }) => {
      await page.mouse.move(a.x, a.y);
      await page.mouse.down();
      await page.mouse.move((a.x + b.x) / 2, b.y);
      await page.mouse.move(b.x, b.y);
      await page.mouse.up();
    };
    await drag(at(2.02, 1), at(4.01, 1));
    const segs = () =>
      page.evaluate(() =>
        (window as unknown as { tl: { segments(): { start: number; end: number; who: number }[] } }).tl.segments(),
      );
    const [s] = await segs();
    expect(s.who).toBe(1);
    expect(s.start).toBeCloseTo(2, 6); // snapped to 0.1 s
    expect(s.end).toBeCloseTo(4, 6);
    await drag(at(3, 1), at(5, 1)); // grab the body: moved by 2 s
    const [m] = await segs();
    expect(m.start).toBeCloseTo(4, 6);
    expect(m.end).toBeCloseTo(6, 6);
    expect(await focused(page)).toBe('tl');
    expect(errors).toEqual([]);
    await page.close();
  });

  it('S toggles snapping and reports it (onSnap); setSnap sets it without a report', async () => {
    const page = await openPage();
    await page.focus('#tl');
    const state = () =>
      page.evaluate(() => {
        const w = window as unknown as {
          tl: { snapping: boolean; editor: { snapStep: number; snapTolerance: number } };
          snapCalls: boolean[];
        };
        return { on: w.tl.snapping, step: w.tl.editor.snapStep, tol: w.tl.editor.snapTolerance, calls: w.snapCalls };
      });
    expect(await state()).toEqual({ on: true, step: 0.1, tol: 0.08, calls: [] });
    await page.keyboard.press('s');
    expect(await state()).toEqual({ on: false, step: 0, tol: 0, calls: [false] });
    await page.keyboard.press('s');
    expect(await state()).toEqual({ on: true, step: 0.1, tol: 0.08, calls: [false, true] });
    await page.evaluate(() => (window as unknown as { tl: { setSnap(on: boolean): void } }).tl.setSnap(false));
    expect(await state()).toEqual({ on: false, step: 0, tol: 0, calls: [false, true] });
    await page.close();
  });
});
