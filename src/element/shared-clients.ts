/**
 * One client (one model load, one set of Workers) per model for every <s2m-conversation> on a page; the
 * Workers end when the last element using that model leaves the DOM.
 */
import { S2MClient } from '../inference/client';
import { WorkerClient } from '../inference/workers';
import type { ModelMeta } from '../model/meta';
import { fetchMeta } from '../model/meta-fetch';

export interface Shared {
  /** The client once its model has loaded (rejects with the load's error). */
  client: Promise<S2MClient>;
  workers: WorkerClient;
  users: number;
}
const clients = new Map<string, Shared>();
/** Model loads so far, per page (the browser test checks that elements share one). */
export const modelLoads = { count: 0 };
/** Clients alive (each holds its Workers): 0 once every element has left the DOM. */
export const liveClients = (): number => clients.size;

const manifests = new Map<string, Promise<{ default: string; live?: string }>>();

/** <assets>models/manifest.json, fetched once per page. */
function manifest(assets: string): Promise<{ default: string; live?: string }> {
  const url = new URL('models/manifest.json', assets).href;
  let m = manifests.get(url);
  if (!m) {
    m = fetch(url).then(async (r) => {
      if (!r.ok)
        throw new Error(
          `${url} is missing (HTTP ${r.status}): copy the assets beside the page (npx s2m-net-web-assets public/), set the element's assets attribute to where they are, or give it a model attribute.`,
        );
      return (await r.json()) as { default: string; live?: string };
    });
    m.catch(() => manifests.delete(url));
    manifests.set(url, m);
  }
  return m;
}

/** The model's URL stem: the attribute (relative to the page), else the manifest's default under <assets>models/. */
export async function modelStem(attr: string | null, assets: string): Promise<string> {
  if (attr) return new URL(attr, document.baseURI).href;
  return new URL(`models/${(await manifest(assets)).default}`, assets).href;
}

/**
 * Live mode's generator: the live-model attribute, else (with the default model) the manifest's `live` one, a causal
 * generator made for the edge of the window; undefined: the element's own model serves live mode too.
 */
export async function liveModelStem(
  liveAttr: string | null,
  modelAttr: string | null,
  assets: string,
): Promise<string | undefined> {
  if (liveAttr) return new URL(liveAttr, document.baseURI).href;
  if (modelAttr) return undefined;
  const live = (await manifest(assets)).live;
  return live ? new URL(`models/${live}`, assets).href : undefined;
}

/** The metadata of the generator live mode uses (liveModelStem, else the element's own model), validated. */
export async function liveModelMeta(
  liveAttr: string | null,
  modelAttr: string | null,
  assets: string,
): Promise<ModelMeta> {
  const stem = (await liveModelStem(liveAttr, modelAttr, assets)) ?? (await modelStem(modelAttr, assets));
  return fetchMeta((url) => fetch(url), `${stem}.json`);
}

/** The shared client of a model (stem), created and loaded on first use; assets: where ort/ is. */
export function acquire(stem: string, assets: string): Shared {
  let s = clients.get(stem);
  if (!s) {
    const workers = new WorkerClient();
    modelLoads.count++;
    const client = workers.load(stem, assets).then((meta) => {
      void workers.warmUpWhenIdle(); // the feature Workers warmed on speech-like sound once the first work is done
      return S2MClient.wrap(workers, meta);
    });
    client.catch(() => {}); // the element reports it where it awaits the client
    s = { client, workers, users: 0 };
    clients.set(stem, s);
  }
  s.users++;
  return s;
}

export function release(stem: string): void {
  const s = clients.get(stem);
  if (s && --s.users === 0) {
    clients.delete(stem);
    s.workers.dispose();
  }
}
