/** The page's long-lived parts: the stage, the model client (Workers), the project store, the VAD. */
import { S2MClient } from '../../src/inference/client';
import { ProjectStore } from '../../src/project/store';
import { Stage } from '../../src/stage/stage';
import { VadClient } from '../../src/vad/client';
import { els } from './dom';

export const stage = new Stage(els.stage);
export const client = new S2MClient();
export const store = new ProjectStore();
export const vad = new VadClient(document.baseURI);
