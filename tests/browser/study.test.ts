/**
 * A participant takes a whole study in headless Chromium, against the real study server (python -m s2m.study serve
 * on the built page): consent, instructions, sound check, every paired trial (answers locked until the pair has
 * played), a reload mid-study that resumes at the same trial with the earlier answers kept, and the completion code;
 * no request of the page names a condition; the heartbeat, and a session the server expired ending on its own page.
 */
import { type ChildProcess, execFileSync, spawn } from 'node:child_process';
import { mkdirSync, mkdtempSync, readFileSync, statSync } from 'node:fs';
import { type AddressInfo, createServer } from 'node:net';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { launchChromium, OUT } from './harness';

const py = resolve('.venv/bin/python');
let server: ChildProcess;
let base = '';
let browser: Browser;
let dir = '';

type StudyPage = {
  step: string;
  trial: number;
  beeps?: number;
  state: { total: number; schedule: { id: string; note: string }[] };
};
type StoredTrial = { id: string; kind: string; expect?: string };

/** What the participant sees of a trial on the screen (its kind, a check's drawn instruction), which the page is
 * never sent: the researcher's export holds it. */
async function seen(trial: string): Promise<StoredTrial> {
  const r = await fetch(`${base}/admin/export.json`, { headers: { Authorization: `Basic ${btoa('r:pw')}` } });
  const data = (await r.json()) as { participants: { schedule: StoredTrial[] }[] };
  return data.participants.flatMap((p) => p.schedule).find((t) => t.id === trial)!;
}
const studyState = (page: Page) => page.evaluate(() => (window as unknown as { __study: StudyPage }).__study);

async function get(
  path: string,
  token?: string,
): Promise<{ state: { answered: Record<string, string>; next: number } }> {
  const r = await fetch(`${base}${path}`, { headers: token ? { 'X-Study-Token': token } : {} });
  return r.json();
}

/** A port the OS has just given out and taken back: free, unlike a random pick (which once hit one in use). */
async function freePort(): Promise<number> {
  const srv = createServer();
  await new Promise<void>((r) => srv.listen(0, '127.0.0.1', r));
  const { port } = srv.address() as AddressInfo;
  await new Promise((r) => srv.close(r));
  return port;
}

/** `python -m s2m.study serve` on a free port; resolves once it answers (a first run compiles the package: slow). */
async function startServer(folder: string): Promise<{ url: string; proc: ChildProcess }> {
  const port = await freePort();
  const proc = spawn(py, ['-m', 's2m.study', 'serve', folder, '--port', String(port), '--dist', 'dist'], {
    env: { ...process.env, PYTHONPATH: 'export', S2M_STUDY_PASSWORD: 'pw' },
    stdio: 'inherit',
  });
  let exited: number | null = null;
  proc.on('exit', (code) => (exited = code ?? -1));
  const url = `http://127.0.0.1:${port}`;
  for (let i = 0; i < 900; i++) {
    if (exited !== null) throw new Error(`the study server exited (${exited}) before answering`);
    try {
      if ((await fetch(`${url}/api/study`)).ok) return { url, proc };
    } catch {}
    await new Promise((r) => setTimeout(r, 100));
  }
  proc.kill();
  throw new Error('the study server did not answer within 90 s');
}

beforeAll(async () => {
  dir = mkdtempSync(join(tmpdir(), 's2m-study-'));
  // a small study: 2 contrasts × 2 clips of 1 s (silence) with one attention check and the identical pair
  execFileSync(
    py,
    [
      '-c',
      `import sys; sys.path.insert(0, 'export/tests/study'); from study_helpers import small_spec; from pathlib import Path; small_spec(Path(sys.argv[1]), clips=2)`,
      join(dir, 's'),
    ],
    { env: { ...process.env, PYTHONPATH: 'export' } },
  );
  ({ url: base, proc: server } = await startServer(join(dir, 's')));
  browser = await launchChromium();
}, 120_000);

afterAll(async () => {
  await browser?.close();
  server?.kill();
});

/** Opens the study at `url` and goes through consent, instructions and the sound check to the first trial. */
async function toFirstTrial(page: Page, url: string): Promise<void> {
  await page.goto(`${url}/study.html`);
  await page.click('#agree');
  await page.click('#begin');
  const beeps = (await studyState(page)).beeps!;
  await page.click('#beeps');
  await page.click(`#beep-answers button[data-n="${beeps}"]`);
  await page.waitForFunction(() => (window as unknown as { __study: StudyPage }).__study.step === 'trial');
}

async function answerTrial(page: Page): Promise<void> {
  const s = await studyState(page);
  const trial = s.state.schedule[s.trial];
  const first = page.locator('#answers button').first();
  await expect(first.isDisabled()).resolves.toBe(true); // locked until the pair has played to the end
  await page.click('#play');
  await page.waitForFunction(() => !document.querySelector<HTMLButtonElement>('#answers button')?.disabled, null, {
    timeout: 20_000,
  });
  // the note image was shown over the pair while it played; what it says is the server's (a check's instruction)
  const note = page.locator('#trial .note').first();
  await expect(note.evaluate((n: HTMLImageElement) => n.complete && n.naturalWidth)).resolves.toBe(720);
  const stored = await seen(trial.id);
  const choice = stored.kind === 'attention' ? stored.expect! : 'left';
  if (stored.kind === 'attention') {
    await expect(note.isVisible()).resolves.toBe(true); // shown again once the pair has ended
    mkdirSync(OUT, { recursive: true });
    await page.locator('.pair').screenshot({ path: join(OUT, 'study-attention-check.png') });
  }
  await page.click(`#answers button[data-choice="${choice}"]`);
  await page.waitForFunction((t) => {
    const st = (window as unknown as { __study: StudyPage }).__study;
    return (st.trial !== t && st.step === 'trial') || st.step === 'done';
  }, s.trial);
}

describe('the participant page with the study server', () => {
  it('takes a whole study; a reload resumes at the same trial with earlier answers kept', async () => {
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    const page = await context.newPage();
    const errors: string[] = [];
    page.on('pageerror', (e) => errors.push(e.message));
    const urls: string[] = [];
    page.on('request', (r) => urls.push(r.url()));
    await page.goto(`${base}/study.html`);
    await page.click('#agree');
    await page.click('#begin');
    const beeps = (await studyState(page)).beeps!;
    await page.click('#beeps');
    await page.click(`#beep-answers button[data-n="${beeps === 2 ? 3 : 2}"]`); // a wrong count is refused
    await expect(page.textContent('#beep-feedback')).resolves.toMatch(/not the number/);
    await page.click(`#beep-answers button[data-n="${beeps}"]`);
    await page.waitForFunction(() => (window as unknown as { __study: StudyPage }).__study.step === 'trial');
    const total = (await studyState(page)).state.total;
    expect(total).toBe(6); // 4 pairs, an attention check, the identical pair
    await answerTrial(page);
    await answerTrial(page);
    const token = await page.evaluate(() => Object.entries(localStorage).find(([k]) => k.endsWith(':token'))?.[1]);
    const before = await get('/api/state', token);
    expect(Object.keys(before.state.answered)).toHaveLength(2);
    await page.reload();
    await page.waitForFunction(() => (window as unknown as { __study: StudyPage }).__study.step === 'trial');
    expect((await studyState(page)).trial).toBe(2); // the same trial, not the start
    expect(await page.evaluate(() => (document.getElementById('progress') as HTMLProgressElement).value)).toBe(2);
    for (let i = 2; i < total; i++) await answerTrial(page);
    await page.waitForFunction(() => (window as unknown as { __study: StudyPage }).__study.step === 'done');
    await expect(page.textContent('#done-code')).resolves.toBe('Your completion code: OKCODE');
    const after = await get('/api/state', token);
    expect(Object.keys(after.state.answered)).toHaveLength(total);
    for (const [k, v] of Object.entries(before.state.answered)) expect(after.state.answered[k]).toBe(v);
    const csv = await (
      await fetch(`${base}/admin/export.csv`, { headers: { Authorization: `Basic ${btoa('r:pw')}` } })
    ).text();
    const lines = csv.trim().split('\n');
    expect(lines).toHaveLength(total + 1);
    const head = lines[0].split(',');
    const row = Object.fromEntries(lines[1].split(',').map((v, i) => [head[i], v]));
    expect(row.plays).toBe('1'); // every interaction is logged per trial
    expect(lines.slice(1).map((l) => l.split(',')[head.indexOf('seeks')])).toEqual(Array(total).fill('0')); // play only
    const stimuli = urls.filter((u) => u.includes('/stimuli/'));
    expect(stimuli.some((u) => u.endsWith('.f32'))).toBe(true);
    // blinded names only, each trial's own
    for (const u of stimuli) expect(u).toMatch(/\/stimuli\/(t\/p\d+t\d+\/[0-9a-f]{24}\.(f32|png)|c\d+\/audio\.wav)$/);
    expect(Number(row.first_end_ms)).toBeGreaterThan(Number(row.first_play_ms));
    expect(Number(row.response_ms)).toBeGreaterThan(0);
    expect(errors).toEqual([]);
    await context.close();
  }, 120_000);

  it('a busy server is waited for, and an answer it never acknowledged is sent again after a reload', async () => {
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    const page = await context.newPage();
    const errors: string[] = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await toFirstTrial(page, base);
    const token = await page.evaluate(() => Object.entries(localStorage).find(([k]) => k.endsWith(':token'))?.[1]);
    // the database is busy twice (503, Retry-After 1), then takes the answer
    let busy = 0;
    await page.route('**/api/trials', (r) =>
      ++busy <= 2 ? r.fulfill({ status: 503, headers: { 'Retry-After': '1' }, json: { error: 'busy' } }) : r.continue(),
    );
    await answerTrial(page);
    expect(busy).toBe(3);
    expect(Object.keys((await get('/api/state', token)).state.answered)).toHaveLength(1);
    // the connection drops for good while the next answer is sent: the page says so; the answer is kept
    await page.unroute('**/api/trials');
    await page.route('**/api/trials', (r) => r.abort('connectionreset'));
    const second = (await studyState(page)).state.schedule[1].id;
    await page.click('#play');
    await page.waitForFunction(() => !document.querySelector<HTMLButtonElement>('#answers button')?.disabled, null, {
      timeout: 20_000,
    });
    await page.click('#answers button[data-choice="right"]');
    await page.waitForFunction(() => !document.getElementById('message')!.hidden, null, { timeout: 20_000 });
    await expect(page.textContent('#message-text')).resolves.toMatch(/cannot be reached/);
    expect(Object.keys((await get('/api/state', token)).state.answered)).toHaveLength(1);
    await page.unroute('**/api/trials');
    await page.reload(); // the kept answer goes first, then the study continues after it
    await page.waitForFunction(() => (window as unknown as { __study: StudyPage }).__study.step === 'trial');
    const after = (await get('/api/state', token)).state;
    expect(after.answered[second]).toBe('right');
    expect((await studyState(page)).trial).toBe(2);
    expect(errors).toEqual([]);
    await context.close();
  }, 120_000);

  it('a window below the minimum size says so and continues once it is large enough', async () => {
    const context = await browser.newContext({ viewport: { width: 800, height: 500 } });
    const page = await context.newPage();
    await page.goto(`${base}/study.html`);
    await expect(page.locator('#message-text')).toBeTruthy();
    await page.waitForFunction(() => /at least 1024 × 600/.test(document.getElementById('message-text')!.textContent!));
    await page.setViewportSize({ width: 1280, height: 800 });
    await page.waitForFunction(() => (window as unknown as { __study: StudyPage }).__study.step === 'consent');
    await context.close();
  });

  it('a server that cannot be reached says so and offers a reload', async () => {
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    const page = await context.newPage();
    await page.route('**/api/study', (r) => r.fulfill({ status: 503, body: '' }));
    await page.goto(`${base}/study.html`);
    await page.waitForFunction(() => !document.getElementById('message')!.hidden);
    await expect(page.textContent('#message-text')).resolves.toMatch(/could not be loaded \(HTTP 503\).*reload/);
    await expect(page.isVisible('#reload')).resolves.toBe(true);
    await context.close();
  });

  it('the open page beats a heartbeat; a session the server expired ends on its own page, no reload', async () => {
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    const page = await context.newPage();
    await page.route('**/api/study', async (r) => {
      const spec = await (await r.fetch()).json();
      await r.fulfill({ json: { ...spec, heartbeatSeconds: 0.3 } });
    });
    let beats = 0;
    await page.route('**/api/heartbeat', (r) =>
      ++beats < 3
        ? r.continue()
        : r.fulfill({
            status: 410,
            json: {
              error: 'Your visit expired after a long pause.',
              expired: true,
              code: 'TIMEDOUT1',
              redirect: 'https://app.prolific.com/submissions/complete?cc=TIMEDOUT1',
            },
          }),
    );
    await page.goto(`${base}/study.html`);
    await page.click('#agree');
    await page.waitForFunction(() => (window as unknown as { __study: StudyPage }).__study.step === 'expired', null, {
      timeout: 20_000,
    }); // on the instructions: the beats went on, the third was told the session had expired
    expect(beats).toBe(3);
    await expect(page.textContent('#done-text')).resolves.toMatch(/expired after a long pause/);
    await expect(page.textContent('#done-code')).resolves.toBe('Your code: TIMEDOUT1');
    await expect(page.getAttribute('#done-link', 'href')).resolves.toMatch(/cc=TIMEDOUT1$/);
    await expect(page.isVisible('#reload')).resolves.toBe(false);
    await page.unroute('**/api/heartbeat');
    await page.route('**/api/session', (r) =>
      r.fulfill({
        status: 410,
        json: { error: 'Your visit expired after a long pause.', expired: true, code: null, redirect: null },
      }),
    );
    await page.reload(); // the same end, not a reload loop
    await page.waitForFunction(() => (window as unknown as { __study: StudyPage }).__study.step === 'expired');
    await expect(page.isVisible('#reload')).resolves.toBe(false);
    await expect(page.isVisible('#done-link')).resolves.toBe(false);
    await context.close();
  });

  it('pre-rendered WebM stimuli (npm run study -- render): two videos follow the one audio clock', async () => {
    const folder = join(dir, 'webm');
    execFileSync(
      py,
      [
        '-c',
        `import sys; sys.path.insert(0, 'export/tests/study'); from study_helpers import small_spec; from pathlib import Path; small_spec(Path(sys.argv[1]), clips=1, conditions=('A', 'B'), contrasts=(('A', 'B'),), attention=0, identical=False)`,
        folder,
      ],
      { env: { ...process.env, PYTHONPATH: 'export' } },
    );
    execFileSync(process.execPath, ['scripts/study.mjs', 'render', folder], { stdio: 'inherit' }); // npm run study -- render
    const spec = JSON.parse(readFileSync(join(folder, 'spec.json'), 'utf8'));
    expect(spec.stimuli).toBe('webm');
    expect(statSync(join(folder, spec.clips[0].video.A)).size).toBeGreaterThan(1000);
    const { url, proc: srv } = await startServer(folder);
    try {
      const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
      const page = await context.newPage();
      await toFirstTrial(page, url);
      expect(await page.isVisible('#left-video')).toBe(true);
      expect(await page.isVisible('#left')).toBe(false);
      await page.click('#play');
      await page.waitForFunction(() => !document.querySelector<HTMLButtonElement>('#answers button')?.disabled, null, {
        timeout: 20_000,
      });
      const t = await page.evaluate(() => [
        (document.getElementById('left-video') as HTMLVideoElement).currentTime,
        (document.getElementById('right-video') as HTMLVideoElement).currentTime,
      ]);
      expect(t[0]).toBeGreaterThan(0.5); // both videos played with the audio (1 s clip)
      expect(t[1]).toBeGreaterThan(0.5);
      await page.click('#answers button[data-choice="left"]');
      await page.waitForFunction(() => (window as unknown as { __study: StudyPage }).__study.step === 'done');
      await context.close();
    } finally {
      srv.kill();
    }
  }, 120_000);
});
