/**
 * <s2m-conversation> (src/element/conversation.ts) in web/element.html: two elements share one model load, each
 * generates the sample and poses its avatars; a bad src is an error event with a message, not an exception; an
 * element removed mid-generation ends cleanly and the last one out ends the Workers.
 */
import { join } from 'node:path';
import { afterAll, beforeAll, expect, it } from 'vitest';
import { type App, OUT, openApp } from './harness';
import { buildVrm } from './vrm-fixture';

type El = HTMLElement & {
  motion: { frames: number } | null;
  generate(): Promise<unknown>;
  seek(t: number): void;
  setMarking(s: { start: number; end: number; who: number }[]): Promise<{ frames: number } | null>;
};

let app: App;
beforeAll(async () => {
  app = await openApp('element.html');
});
afterAll(async () => app?.close());

it('two elements generate the sample with one model load, and their stages show it', async () => {
  await app.page.waitForFunction(
    () => ['a', 'b'].every((id) => ((document.getElementById(id) as El).motion?.frames ?? 0) > 0),
    null,
    { timeout: 120_000 },
  );
  const loads = await app.page.evaluate(
    () => (window as unknown as { __element: { modelLoads: { count: number } } }).__element.modelLoads.count,
  );
  expect(loads).toBe(1);
  const frames = await app.page.evaluate(() => (document.getElementById('a') as El).motion!.frames);
  expect(frames).toBeGreaterThan(300);
  const shot = (t: number) =>
    app.page.evaluate(async (t) => {
      const el = document.getElementById('a') as El;
      el.seek(t);
      await new Promise((r) => setTimeout(r, 300));
      return el.shadowRoot!.querySelector('canvas')!.toDataURL();
    }, t);
  expect(await shot(2)).not.toBe(await shot(12)); // the avatars move with the audio clock
  // a marking edit regenerates and says so with a motion event
  const again = await app.page.evaluate(() =>
    (document.getElementById('a') as El).setMarking([{ start: 0, end: 5, who: 1 }]).then((c) => c?.frames ?? 0),
  );
  expect(again).toBe(frames);
  await app.page.screenshot({ path: join(OUT, 'element.png') });
  expect(app.consoleErrors, app.consoleErrors.join('\n')).toEqual([]);
});

it('a bad src is an error event with the reason, never an exception in the host page', async () => {
  const r = await app.page.evaluate(async () => {
    const el = document.createElement('s2m-conversation') as El;
    const got = new Promise<string>((res) =>
      el.addEventListener('error', (e) => res((e as unknown as CustomEvent).detail.message)),
    );
    el.setAttribute('src', 'samples/nope.ogg');
    document.body.append(el);
    const message = await got;
    const result = await el.generate(); // the method resolves (null) instead of throwing
    el.remove();
    return { message, result };
  });
  // the preview server answers unknown paths with its page (200), so this is the decoder's refusal
  expect(r.message).toMatch(/nope\.ogg.*(could not be loaded \(HTTP 404\)|could not be decoded as audio)/);
  expect(r.result).toBeNull();
});

it('avatars: a VRM per seat; a seat whose file is missing keeps its own, with an error event naming it', async () => {
  const vrm = buildVrm('1.0', { mesh: true });
  await app.page.route('**/avatars/*', (route) =>
    route.request().url().endsWith('/one.vrm')
      ? route.fulfill({ status: 200, body: vrm, contentType: 'model/gltf-binary' })
      : route.fulfill({ status: 404 }),
  );
  const r = await app.page.evaluate(async () => {
    const el = document.createElement('s2m-conversation');
    const errors: string[] = [];
    el.addEventListener('error', (e) => errors.push(e.detail.message));
    const done = new Promise<boolean[]>((res) => el.addEventListener('avatars', (e) => res(e.detail.seats)));
    el.setAttribute('avatars', 'avatars/one.vrm - avatars/missing.vrm');
    document.body.append(el);
    const seats = await done;
    el.setAttribute('avatars', 'a b c d'); // four files for three seats
    await new Promise((res) => setTimeout(res, 200));
    el.remove();
    return { seats, errors };
  });
  expect(r.seats).toEqual([true, false, false]);
  expect(r.errors[0]).toMatch(
    /avatar for seat 3 \(avatars\/missing\.vrm\) could not be loaded \(HTTP 404\); that seat keeps/,
  );
  expect(r.errors[1]).toMatch(/names 4 files; give at most three/);
});

it('removing every element mid-generation ends cleanly and ends the shared Workers', async () => {
  const r = await app.page.evaluate(async () => {
    const errors: string[] = [];
    addEventListener('error', (e) => errors.push(String(e.message)));
    addEventListener('unhandledrejection', (e) => errors.push(String(e.reason)));
    for (const id of ['a', 'b']) document.getElementById(id)!.remove();
    const el = document.createElement('s2m-conversation') as El;
    el.setAttribute('src', 'samples/conversation.ogg');
    document.body.append(el);
    const live = () => (window as unknown as { __element: { liveClients(): number } }).__element.liveClients();
    for (let i = 0; i < 100 && live() === 0; i++) await new Promise((res) => setTimeout(res, 50));
    const during = live();
    el.remove(); // mid-generation
    await new Promise((res) => setTimeout(res, 1500));
    const after = live();
    return { errors, during, after };
  });
  expect(r.errors).toEqual([]);
  expect(r.during).toBe(1);
  expect(r.after).toBe(0); // the last element out terminated the Workers
});
