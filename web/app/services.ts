/** The page's long-lived parts: the stage, the model client (Workers), the project store, the VAD. */
import { WorkerClient } from '../../src/inference/workers';
import { ProjectStore } from '../../src/project/store';
import { Stage } from '../../src/stage/stage';
import { VadClient } from '../../src/vad/client';
import { els } from './dom';

export const store = new ProjectStore();
/**
 * The autosaved work, read from IndexedDB as the page starts: the read runs while the stage is built and the panels
 * are installed (restoreOrSample awaits it). Read once per page load.
 */
export const savedWork = store.loadWithFeatures();
savedWork.catch(() => {}); // restoreOrSample reports a failed read; this keeps it from counting as unhandled meanwhile
export const stage = new Stage(els.stage);
export const client = new WorkerClient(); // the package's S2MClient wraps one; the app uses its warm-ups too
export const vad = new VadClient(document.baseURI);
