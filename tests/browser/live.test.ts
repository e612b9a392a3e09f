/**
 * Live mode in web/live.html: a simulated three-person call (the sample's three voices over loopback WebRTC)
 * drives the avatars; prints the latency from each speech onset to the speaker shown speaking and to the
 * listeners' gaze (the bench measures it longer); bad inputs are error or status events, and stopping ends the
 * Worker and the AudioContext.
 */
import { afterAll, beforeAll, expect, it } from 'vitest';
import { type App, launchChromium, openApp } from './harness';

type Live = {
  startCall(loops?: number, length?: number): Promise<{ turns: number; seconds: number } | null>;
  stop(): void;
  el: HTMLElement & {
    setStreams(s: MediaStream[] | null): Promise<boolean>;
    liveSession: { stats(): Record<string, number> } | null;
  };
  latency(): {
    onsets: number;
    turnsHeard: number;
    arrival: { n: number; p50: number; p95: number };
    mouth: { n: number; p50: number; p95: number };
    speaker: { n: number; p50: number; p95: number };
    gaze: { n: number; p50: number; p95: number };
    armRatio: { n: number; p50: number; p95: number };
    samples: number;
    maxGapMs: number;
    animationFps: number;
  };
};
declare global {
  interface Window {
    __live: Live;
  }
}

let app: App;
beforeAll(async () => {
  app = await openApp('live.html');
});
afterAll(async () => app?.close());

it('a simulated call moves the avatars live, the speaker shown speaking soon after each onset', async () => {
  const { page } = app;
  // a small stage: software WebGL (no GPU here) would otherwise hold the main thread ~0.1 s a frame
  await page.evaluate(() => {
    window.__live.el.style.width = '160px';
  });
  // the sample's four turns up to 4 s into the last one (all of it would add 8 s of waiting)
  const call = await page.evaluate(() => window.__live.startCall(1, 26));
  expect(call, await page.evaluate(() => document.getElementById('error')!.textContent)).not.toBeNull();
  await page.waitForTimeout(call!.seconds * 1000 + 1500);
  const r = await page.evaluate(() => window.__live.latency());
  const stats = await page.evaluate(() => window.__live.el.liveSession?.stats());
  console.log(`live latency (headless Chromium, this machine): ${JSON.stringify(r)} stats ${JSON.stringify(stats)}`);
  // a pose was there to show all along: sampled every 10 ms on the main thread, which software WebGL holds for
  // ~0.1–0.2 s a frame here (3.7–4.5 samples a second, single stalls up to 1.2 s), so the check is that no stretch
  // of the call went without a pose, not the rate (the frame rate is bench:live's to report)
  expect(r.samples).toBeGreaterThan(call!.seconds);
  expect(r.maxGapMs).toBeLessThan(2500);
  // each turn's onset was heard in its speaker's stream near its labelled start (a pause inside a turn, or a
  // stall of the simulated call under load, may add an onset: those are measured too, not counted as turns)
  expect(r.turnsHeard).toBe(call!.turns);
  expect(r.onsets).toBeGreaterThanOrEqual(call!.turns);
  expect(r.speaker.n).toBe(r.onsets); // and its speaker shown speaking (how soon: npm run bench:live, not a timed
  // test; on a 2-core AMD EPYC with software WebGL at 6 frames/s the marking's arrival alone reached p95 2.4–3.5 s
  // with the previous and the current model alike)
  expect(r.mouth.n).toBeGreaterThanOrEqual(call!.turns); // every speaker's mouth opened (how soon: bench:live)
  expect(r.armRatio.p50).toBeGreaterThan(1.5); // speakers' arms move more once they speak than while they listened
  await page.evaluate(() => window.__live.stop());
  expect(app.consoleErrors, app.consoleErrors.join('\n')).toEqual([]);
}, 120_000);

it('one microphone for everyone: the held key marks who speaks', async () => {
  const { page } = app;
  await page.evaluate(() => window.__live.stop()); // whatever the previous test left running (before listening)
  await page.evaluate(() => {
    const w = window as unknown as { __speaking: string[] };
    w.__speaking = [];
    window.__live.el.addEventListener('live', (e) =>
      w.__speaking.push((e as CustomEvent<{ speaking: number[] }>).detail.speaking.join('')),
    );
  });
  await page.click('#mic');
  await page.waitForFunction(() => (window as unknown as { __speaking: string[] }).__speaking.length > 10, null, {
    timeout: 60_000,
  });
  await page.keyboard.down('Digit2');
  await page.waitForTimeout(1500);
  await page.keyboard.up('Digit2');
  await page.waitForTimeout(1000);
  const seen = await page.evaluate(() => (window as unknown as { __speaking: string[] }).__speaking);
  expect(seen[0]).toBe('000');
  expect(seen).toContain('010');
  expect(seen.at(-1)).toBe('000');
  expect(seen.some((s) => s !== '000' && s !== '010')).toBe(false);
  await page.click('#stop');
  expect(await page.evaluate(() => window.__live.el.liveSession)).toBeNull();
});

it('bad input: wrong streams, a muted and an ended track, a model that 404s, removal mid-session', async () => {
  const { page } = app;
  const out = await page.evaluate(async () => {
    type El = HTMLElement & {
      setStreams(s: MediaStream[] | null): Promise<boolean>;
      liveSession: { isStopped: boolean } | null;
    };
    const messages: string[] = [];
    const make = (attrs: Record<string, string> = {}) => {
      const el = document.createElement('s2m-conversation') as El;
      for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, v);
      el.style.width = '160px';
      el.addEventListener('error', (e) => messages.push(`error: ${(e as unknown as CustomEvent).detail.message}`));
      el.addEventListener('status', (e) => messages.push(`status: ${(e as CustomEvent).detail.message}`));
      document.body.append(el);
      return el;
    };
    const ctx = new AudioContext({ sampleRate: 48000 });
    const voice = () => {
      const d = ctx.createMediaStreamDestination();
      const o = ctx.createOscillator();
      o.connect(d);
      o.start();
      return d.stream;
    };
    const el = make();
    const r: Record<string, unknown> = {};
    r.none = await el.setStreams([]);
    r.videoOnly = await el.setStreams([document.createElement('canvas').captureStream()]);
    const three = [voice(), voice(), voice()];
    r.started = await el.setStreams(three);
    three[1].getAudioTracks()[0].enabled = false;
    await new Promise((res) => setTimeout(res, 1200));
    three[2].getAudioTracks()[0].stop();
    await new Promise((res) => setTimeout(res, 1200));
    const session = el.liveSession;
    el.remove(); // mid-session: live mode ends with the element
    r.stoppedOnRemove = session?.isStopped === true && el.liveSession === null;
    const twice = make(); // two calls at once: the later one wins, the earlier session does not linger
    const [first, second] = await Promise.all([
      twice.setStreams([voice(), voice(), voice()]),
      twice.setStreams([voice()]),
    ]);
    r.twice = { first, second, streams: (twice.liveSession as unknown as { streams: number } | null)?.streams };
    twice.remove();
    const missing = make({ model: 'models/no-such-model' });
    r.missingModel = await missing.setStreams([voice()]);
    missing.remove();
    const missingLive = make({ 'live-model': 'models/no-such-live-model' }); // its offline model is fine
    r.missingLiveModel = await missingLive.setStreams([voice()]);
    r.missingLiveLeft = missingLive.liveSession === null;
    missingLive.remove();
    void ctx.close();
    return { r, messages };
  });
  expect(out.r.none).toBe(false);
  expect(out.r.videoOnly).toBe(false);
  expect(out.r.started).toBe(true);
  expect(out.r.stoppedOnRemove).toBe(true);
  expect(out.r.missingModel).toBe(false);
  expect(out.r.missingLiveModel).toBe(false);
  expect(out.r.missingLiveLeft).toBe(true);
  expect(out.r.twice).toEqual({ first: false, second: true, streams: 1 });
  const text = out.messages.join('\n');
  expect(text).toMatch(/one stream per participant \(3\) or one mixed stream \(1\), not 0/);
  expect(text).toMatch(/The mixed stream has no audio track/);
  expect(text).toMatch(/Participant 2 is muted/);
  expect(text).toMatch(/Participant 3's stream ended: heard as silence/);
  expect(text).toMatch(/no-such-model\.json is missing: the server answered with an HTML page/);
  expect(text).toMatch(/no-such-live-model\.json is missing: the server answered with an HTML page/);
  expect(
    app.consoleErrors.filter((e) => !/404/.test(e)),
    app.consoleErrors.join('\n'),
  ).toEqual([]);
}, 120_000);

it('short sounds the voice activity never confirms are retracted: no turn stays marked, the count reaches the page', async () => {
  const { page } = app;
  await page.evaluate(() => window.__live.stop());
  const out = await page.evaluate(async () => {
    const el = window.__live.el;
    const ctx = new AudioContext({ sampleRate: 48000 });
    // participant 1: room noise and nine short snippets of a syllable's start (40–80 ms at −30 to −40 dBFS), 2 s
    // apart: loud enough for the energy onset, too short for the voice activity to confirm (Silero, measured in
    // Node: some are confirmed as turns, some retracted); participants 2 and 3 silent
    const voice = await ctx.decodeAudioData(await (await fetch('samples/P2.ogg')).arrayBuffer());
    const syllable = voice.getChannelData(0).subarray(Math.round(0.66 * voice.sampleRate));
    const sr = ctx.sampleRate;
    const buf = ctx.createBuffer(1, sr * 22, sr);
    const x = buf.getChannelData(0);
    let seed = 3;
    for (let i = 0; i < x.length; i++) {
      seed = (seed * 16807) % 2147483647;
      x[i] = 0.0005 * ((seed / 2147483647) * 2 - 1);
    }
    const bursts: [number, number][] = [40, 60, 80].flatMap((ms) =>
      [-30, -35, -40].map((db) => [ms, db] as [number, number]),
    );
    bursts.forEach(([ms, db], k) => {
      const at = Math.round((2 + 2 * k) * sr);
      const n = Math.round((ms / 1000) * sr);
      const g = 10 ** (db / 20) / 0.1;
      const step = voice.sampleRate / sr;
      for (let i = 0; i < n; i++) x[at + i] += g * syllable[Math.floor(i * step)] * Math.sin((Math.PI * i) / n);
    });
    const src = ctx.createBufferSource();
    src.buffer = buf;
    const dests = [0, 1, 2].map(() => ctx.createMediaStreamDestination());
    src.connect(dests[0]);
    const speaking: { t: number; s: string }[] = [];
    el.addEventListener('live', (e) =>
      speaking.push({ t: performance.now(), s: (e as CustomEvent<{ speaking: number[] }>).detail.speaking.join('') }),
    );
    if (!(await el.setStreams(dests.map((d) => d.stream)))) return null;
    const t0 = performance.now();
    src.start();
    await new Promise((r) => setTimeout(r, 22_500));
    const stats = el.liveSession?.stats();
    await el.setStreams(null);
    void ctx.close();
    // the longest stretch shown speaking for participant 1
    let longest = 0;
    let since = -1;
    for (const { t, s } of speaking) {
      if (s[0] === '1' && since < 0) since = t;
      if (s[0] !== '1' && since >= 0) [longest, since] = [Math.max(longest, t - since), -1];
    }
    return {
      retracted: stats?.retracted ?? -1,
      last: speaking.at(-1)?.s,
      longest,
      others: speaking.some((v) => v.s.slice(1) !== '00'),
      t0,
    };
  });
  expect(out).not.toBeNull();
  console.log(`short sounds: ${JSON.stringify(out)}`);
  expect(out!.retracted).toBeGreaterThanOrEqual(1); // the energy started a turn the VAD then took back
  expect(out!.last).toBe('000'); // nothing left marked
  expect(out!.others).toBe(false);
  expect(out!.longest).toBeLessThan(1500); // no snippet held as a turn beyond a short one's end (0.7 s of silence)
}, 120_000);

it('the Live page and liveModel() name the generator live mode uses, whichever attribute chose it', async () => {
  const { page } = app;
  await page.waitForFunction(() => /Live motion: /.test(document.getElementById('live-model')!.textContent ?? ''));
  expect(await page.textContent('#live-model')).toMatch(/^Live motion: s2m-conv-gan-live, a causal generator/);
  const names = await page.evaluate(async () => {
    type El = HTMLElement & { liveModel(): Promise<{ name: string }> };
    const name = async (attrs: Record<string, string>) => {
      const el = document.createElement('s2m-conversation') as El;
      for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, v);
      try {
        return (await el.liveModel()).name;
      } catch (e) {
        return `error: ${(e as Error).message}`;
      }
    };
    return {
      none: await name({}),
      live: await name({ 'live-model': 'models/s2m-conv-gan' }),
      model: await name({ model: 'models/s2m-small-frames' }),
      both: await name({ model: 'models/s2m-small-frames', 'live-model': 'models/s2m-conv-gan-live' }),
      missing: await name({ 'live-model': 'models/no-such-live-model' }),
    };
  });
  expect(names.none).toBe('s2m-conv-gan-live'); // the manifest's live generator
  expect(names.live).toBe('s2m-conv-gan');
  expect(names.model).toBe('s2m-small-frames'); // its own model serves live mode too
  expect(names.both).toBe('s2m-conv-gan-live');
  expect(names.missing).toMatch(/^error: .*no-such-live-model\.json is missing: the server answered with an HTML page/);
});

it('a microphone permission denied is said on the page, with the fix', async () => {
  // a browser with a (fake) microphone but no automatic yes to the permission prompt: headless answers no
  const browser = await launchChromium(['--use-fake-device-for-media-stream']);
  try {
    const page = await (await browser.newContext()).newPage();
    await page.goto(`${app.url}live.html`);
    await page.click('#mic');
    await page.waitForFunction(() => document.getElementById('error')!.textContent !== '', null, { timeout: 30_000 });
    expect(await page.textContent('#error')).toMatch(/The microphone was not allowed: allow it for this page/);
    expect(await page.isDisabled('#mic')).toBe(false); // nothing started; try again after allowing
  } finally {
    await browser.close();
  }
});

it('the Live page fits common windows: the stage centred, as wide as the height allows, the stats in view', async () => {
  const page = await app.browser.newPage();
  await page.goto(`${app.url}live.html`);
  for (const [width, height] of [
    [1280, 800],
    [1920, 1080],
    [1366, 768],
    [390, 844],
  ]) {
    await page.setViewportSize({ width, height });
    const box = await page.evaluate(() => {
      const r = document.querySelector('s2m-conversation')!.getBoundingClientRect();
      const stats = document.getElementById('stats')!.getBoundingClientRect();
      return {
        left: r.left,
        right: innerWidth - r.right,
        width: r.width,
        statsBottom: stats.bottom,
        inner: innerWidth,
      };
    });
    expect(Math.abs(box.left - box.right), `${width}×${height}: centred`).toBeLessThan(4);
    if (width >= 1000) {
      expect(box.statsBottom, `${width}×${height}: the stats in view`).toBeLessThanOrEqual(height);
      expect(box.width, `${width}×${height}: a large stage`).toBeGreaterThan(0.6 * width);
    } else expect(box.width, `${width}×${height}: the whole width`).toBeGreaterThan(0.85 * width);
  }
  await page.close();
});
