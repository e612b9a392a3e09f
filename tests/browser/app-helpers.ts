/**
 * What the app's browser tests share: one app per file, a fresh first visit
 * (the sample, generated, in new storage) before every test so that no test
 * depends on another's leftovers, and small helpers over window.__s2m.
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import type { Download, Page } from 'playwright-core';
import { afterAll, beforeAll, beforeEach } from 'vitest';
import { type App, OUT, openApp } from './harness';

export interface Seg {
  start: number;
  end: number;
  who: number;
}

let current: App | null = null;
/** The app of the running test file (a view of it: valid once `useFreshApp` has run its beforeAll). */
export const app = new Proxy({} as App, {
  get: (_, k) => Reflect.get(current as App, k),
  set: (_, k, v) => Reflect.set(current as App, k, v),
});

/** Open the app once for this file, and give every test but the first a fresh first visit. */
export function useFreshApp(): void {
  let tests = 0;
  beforeAll(async () => {
    current = await openApp();
  });
  beforeEach(async () => {
    if (tests++ > 0) await app.fresh();
  });
  afterAll(async () => current?.close());
}

export const S = (page: Page = app.page) => page.evaluate(() => window.__s2m.state());
export const shot = (name: string, page: Page = app.page) => page.screenshot({ path: join(OUT, `editor-${name}.png`) });
export const messages = (page: Page = app.page) => page.textContent('#messages');
export const waitText = (sel: string, re: RegExp, page: Page = app.page, timeout = 60_000) =>
  page.waitForFunction(
    ([s, src]) => new RegExp(src).test(document.querySelector(s)!.textContent ?? ''),
    [sel, re.source] as const,
    { timeout },
  );

export async function exportItem(kind: string, count = 1, page: Page = app.page): Promise<Download[]> {
  const got: Download[] = [];
  const done = new Promise<void>((resolve) => {
    const on = (d: Download) => {
      got.push(d);
      if (got.length === count) {
        page.off('download', on);
        resolve();
      }
    };
    page.on('download', on);
  });
  await page.click('#export-menu summary');
  await page.click(`[data-export="${kind}"]`);
  await done;
  return got;
}
export const bytesOf = async (d: Download) => readFileSync((await d.path())!);

export async function rotations(t: number, raw = false, page: Page = app.page): Promise<[string, number[] | null][][]> {
  return page.evaluate(
    ([t, raw]) => {
      const h = window.__s2m;
      h.renderAt(t);
      return [0, 1, 2].map((p) => (raw ? h.rawBoneRotations(p) : h.boneRotations(p)));
    },
    [t, raw] as const,
  );
}
export function movedBones(a: [string, number[] | null][], b: [string, number[] | null][]): number {
  let n = 0;
  a.forEach(([, qa], i) => {
    const qb = b[i][1];
    if (qa && qb && Math.abs(qa[0] * qb[0] + qa[1] * qb[1] + qa[2] * qb[2] + qa[3] * qb[3]) < 1 - 1e-7) n++;
  });
  return n;
}
