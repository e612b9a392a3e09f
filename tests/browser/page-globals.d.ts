/** What the pages put on window for the tests (web/app/test-hook.ts, web/embed.ts, web/bench.ts). */
import type { Stage } from '../../src/stage/stage';
import type { S2MHook } from '../../web/app/test-hook';

declare global {
  interface Window {
    __s2m: S2MHook;
    __embed?: { frames: number; stage: Stage };
    __bench: { decodeAndExtract(url: string, name: string): Promise<unknown> } & Record<string, unknown>;
    /** A test's stash of the real IDBObjectStore.prototype.put while it fakes a full disk. */
    __realPut?: IDBObjectStore['put'];
  }
}
