/** Serve the built app with `vite preview` and drive it in headless Chromium (playwright-core). */
import { existsSync, mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { type Browser, chromium, type Page } from 'playwright-core';
import { type PreviewServer, preview } from 'vite';
import { TIMELINE_LAYOUT as TL } from '../../src/timeline/timeline';

export const OUT = join(process.cwd(), 'test-output', 'browser');

export function chromiumPath(): string {
  const p = process.env.CHROMIUM_PATH ?? '/usr/bin/chromium';
  if (!existsSync(p))
    throw new Error(`Chromium not found at ${p}; install it (apt-get install chromium) or set CHROMIUM_PATH`);
  return p;
}

/** Headless Chromium as every browser test runs it (software WebGL, audio that may play), plus `extra` flags. */
export function launchChromium(extra: string[] = []): Promise<Browser> {
  return chromium.launch({
    executablePath: chromiumPath(),
    args: [
      '--no-sandbox',
      '--disable-gpu',
      '--enable-unsafe-swiftshader',
      '--use-angle=swiftshader',
      '--autoplay-policy=no-user-gesture-required',
      '--disable-background-networking',
      '--disable-component-update',
      '--no-first-run',
      '--disable-sync',
      '--disable-quic',
      ...extra,
    ],
  });
}

export interface App {
  url: string;
  browser: Browser;
  page: Page;
  /** Start `page` over as a first visit (its site storage deleted), loaded and ready. */
  fresh(viewport?: { width: number; height: number }): Promise<Page>;
  consoleErrors: string[];
  /** How confirm() dialogs are answered (accept by default); `dialogs` counts them. */
  acceptDialogs: boolean;
  dialogs: string[];
  close(): Promise<void>;
}

/** Serve the built app (dist/, built once by global-setup.ts) and open it in headless Chromium. */
export async function openApp(path = ''): Promise<App> {
  mkdirSync(OUT, { recursive: true });
  // a fake microphone that plays a speech-like WAV once (then silence)
  const mic = join(OUT, 'fake-mic.wav');
  writeFileSync(
    mic,
    wavBytes([Float32Array.from([...speechLike(6, 48000, 4), ...new Float32Array(48000 * 4)])], 48000),
  );
  const server: PreviewServer = await preview({
    configFile: 'vite.config.ts',
    preview: { port: 0, strictPort: false },
    logLevel: 'warn',
  });
  const url = server.resolvedUrls!.local[0];
  const browser = await launchChromium([
    '--use-fake-ui-for-media-stream',
    '--use-fake-device-for-media-stream',
    `--use-file-for-fake-audio-capture=${mic}%noloop`,
  ]);
  const consoleErrors: string[] = [];
  const control = { acceptDialogs: true, dialogs: [] as string[] };
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  // A failed load's console text has no URL: it is named, so a failure says which file was missing. The browser's
  // own favicon.ico request for the JSON document that fresh() passes through is not the app's and is left out.
  page.on('console', (m) => {
    if (m.type() !== 'error') return;
    const where = m.location().url;
    if (!m.text().startsWith('Failed to load resource')) consoleErrors.push(m.text());
    else if (!where.endsWith('/favicon.ico')) consoleErrors.push(`${m.text()}: ${where}`);
  });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));
  page.on('dialog', (d) => {
    control.dialogs.push(d.message());
    void (control.acceptDialogs ? d.accept() : d.dismiss());
  });
  const load = async () => {
    await page.goto(url + path);
    if (path === '' || path.startsWith('?') || path.startsWith('index')) await waitReady(page);
  };
  await load();
  const app: App = {
    url,
    browser,
    page,
    /**
     * A first visit again: leave the app (a same-origin page without scripts), delete its storage (IndexedDB,
     * local and session storage), load it anew. The page's JavaScript starts from nothing; only the HTTP and
     * compiled-code caches stay, as for a returning visitor who cleared the site's data (3 s, against 9 s for a
     * new browser context that compiles the WASM again).
     */
    async fresh(viewport = { width: 1280, height: 800 }) {
      await page.goto(`${url}models/manifest.json`);
      await page.evaluate(async () => {
        localStorage.clear();
        sessionStorage.clear();
        for (const d of await indexedDB.databases())
          if (d.name)
            await new Promise((resolve, reject) => {
              const q = indexedDB.deleteDatabase(d.name as string);
              q.onsuccess = resolve;
              q.onerror = () => reject(q.error);
              q.onblocked = () => reject(new Error(`deleting IndexedDB ${d.name} is blocked`));
            });
      });
      await page.setViewportSize(viewport);
      consoleErrors.length = 0;
      control.acceptDialogs = true;
      await load();
      return page;
    },
    consoleErrors,
    get acceptDialogs() {
      return control.acceptDialogs;
    },
    set acceptDialogs(v: boolean) {
      control.acceptDialogs = v;
    },
    dialogs: control.dialogs,
    async close() {
      await browser.close();
      await new Promise<void>((r) => server.httpServer.close(() => r()));
    },
  };
  return app;
}

/** Wait until the page has restored its work or opened the sample (and generated it). */
export async function waitReady(page: Page): Promise<void> {
  await page.waitForFunction(() => document.body.dataset.ready === 'true', null, { timeout: 120_000 });
}

/** Page-space point of time fraction f (of the whole recording, unzoomed) on a timeline lane (-1 = waveform). */
export async function timelinePoint(page: Page, lane: number, f: number): Promise<{ x: number; y: number }> {
  // a status line appearing after the scroll can move the timeline, so a point outside the viewport (hit null) or
  // under something else is measured again for a second before it counts as the page layout hiding the lane
  let pt = { x: 0, y: 0 };
  let hit: string | null = null;
  for (let attempt = 0; attempt < 10; attempt++) {
    if (attempt > 0) await page.waitForTimeout(100);
    await page.locator('#timeline').scrollIntoViewIfNeeded(); // as a user scrolls to it on a small screen
    pt = await lanePoint(page, lane, f);
    if (attempt > 0 && (pt.y < 0 || pt.y > (page.viewportSize()?.height ?? Infinity)))
      await page.evaluate(
        (y) => document.getElementById('timeline')!.scrollIntoView({ block: y < 0 ? 'start' : 'end' }),
        pt.y,
      );
    pt = await lanePoint(page, lane, f);
    hit = await page.evaluate(({ x, y }) => document.elementFromPoint(x, y)?.id ?? null, pt);
    if (hit === 'timeline') return pt;
  }
  throw new Error(
    `the timeline is covered at (${pt.x.toFixed(0)}, ${pt.y.toFixed(0)}) by #${hit}: the page layout hides it`,
  );
}

async function lanePoint(page: Page, lane: number, f: number): Promise<{ x: number; y: number }> {
  const box = (await page.locator('#timeline').boundingBox())!;
  const { w, h } = await page.evaluate(() => {
    const c = document.getElementById('timeline') as HTMLCanvasElement;
    return { w: c.width, h: c.height };
  });
  const cy = lane < 0 ? TL.waveHeight / 2 : TL.waveHeight + lane * TL.laneHeight + TL.laneHeight / 2;
  const cx = TL.labelWidth + f * (w - TL.labelWidth);
  return { x: box.x + (cx * box.width) / w, y: box.y + (cy * box.height) / h };
}

export async function dragOnLane(
  page: Page,
  lane: number,
  fromFrac: number,
  toFrac: number,
  shift = false,
): Promise<void> {
  // the page may still be settling (a message appearing moves the timeline, and measuring scrolls it into view):
  // both ends are taken again, together, until neither moved, so the drag starts and ends on the lane it names
  const ends = async () => [await timelinePoint(page, lane, fromFrac), await timelinePoint(page, lane, toFrac)];
  let [a, b] = await ends();
  for (let i = 0; i < 10; i++) {
    await page.waitForTimeout(50);
    const [a2, b2] = await ends();
    if (a2.x === a.x && a2.y === a.y && b2.x === b.x && b2.y === b.y) break;
    [a, b] = [a2, b2];
  }
  if (shift) await page.keyboard.down('Shift');
  await page.mouse.move(a.x, a.y);
  await page.mouse.down();
  await page.mouse.move((a.x + b.x) / 2, a.y, { steps: 4 });
  await page.mouse.move(b.x, b.y, { steps: 4 });
  await page.mouse.up();
  if (shift) await page.keyboard.up('Shift');
}

/** A speech-like test signal: voiced syllables (harmonics of a moving F0 under formant-like weights) separated by pauses. */
export function speechLike(seconds: number, sr: number, seed = 1): Float32Array {
  const x = new Float32Array(Math.round(seconds * sr));
  let s = seed;
  const rnd = () => {
    s = (s * 1103515245 + 12345) % 2147483648;
    return s / 2147483648;
  };
  let t = 0.3;
  while (t < seconds - 0.4) {
    const dur = 0.12 + rnd() * 0.25;
    const f0 = 110 + rnd() * 90;
    const i0 = Math.floor(t * sr);
    const n = Math.floor(dur * sr);
    let ph = 0;
    for (let i = 0; i < n && i0 + i < x.length; i++) {
      const u = i / n;
      const f = f0 * (1 + 0.1 * Math.sin(Math.PI * u));
      ph += (2 * Math.PI * f) / sr;
      let v = 0;
      for (let h = 1; h <= 12; h++)
        v += Math.sin(h * ph) * Math.exp(-((h * f - 700) ** 2) / 2e5) + (0.3 * Math.sin(h * ph)) / h;
      x[i0 + i] = 0.25 * v * Math.sin(Math.PI * u) ** 2;
    }
    t += dur + (rnd() < 0.2 ? 0.5 + rnd() * 0.6 : 0.04 + rnd() * 0.12);
  }
  return x;
}

/** WAV bytes of channels [ch][samples]: 16-bit PCM by default, or 24-bit PCM, or 32-bit float (format 3). */
export function wavBytes(channels: Float32Array[], sr: number, kind: 'pcm16' | 'pcm24' | 'float32' = 'pcm16'): Buffer {
  const n = channels[0].length;
  const c = channels.length;
  const bytes = kind === 'pcm16' ? 2 : kind === 'pcm24' ? 3 : 4;
  const buf = Buffer.alloc(44 + n * c * bytes);
  buf.write('RIFF', 0);
  buf.writeUInt32LE(36 + n * c * bytes, 4);
  buf.write('WAVEfmt ', 8);
  buf.writeUInt32LE(16, 16);
  buf.writeUInt16LE(kind === 'float32' ? 3 : 1, 20);
  buf.writeUInt16LE(c, 22);
  buf.writeUInt32LE(sr, 24);
  buf.writeUInt32LE(sr * c * bytes, 28);
  buf.writeUInt16LE(c * bytes, 32);
  buf.writeUInt16LE(8 * bytes, 34);
  buf.write('data', 36);
  buf.writeUInt32LE(n * c * bytes, 40);
  for (let i = 0; i < n; i++)
    for (let k = 0; k < c; k++) {
      const at = 44 + (i * c + k) * bytes;
      const v = channels[k][i];
      if (kind === 'float32') buf.writeFloatLE(v, at);
      else if (kind === 'pcm24') buf.writeIntLE(Math.round(v * 8388607), at, 3);
      else buf.writeInt16LE(Math.max(-32768, Math.min(32767, Math.round(v * 32767))), at);
    }
  return buf;
}
