/// <reference lib="webworker" />
import { createInferenceHandler } from './handler';
import type { ToInference } from './protocol';

const scope = self as unknown as DedicatedWorkerGlobalScope;
const handle = createInferenceHandler(
  (msg, transfer) => scope.postMessage(msg, transfer ?? []),
  (url) => fetch(url),
);
scope.onmessage = (e: MessageEvent<ToInference>) => void handle(e.data);
