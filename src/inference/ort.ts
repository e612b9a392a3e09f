/**
 * The one module that imports onnxruntime-web (WASM backend). The rest of the
 * code sees GeneratorSession.
 */
import * as ort from 'onnxruntime-web/wasm';
import { generatorIO, MOTION_DIM, PEOPLE, SPEECH_DIM, WINDOW } from '../contracts';

export interface SessionOptions {
  /** URL prefix of ort-wasm-simd-threaded.{mjs,wasm}; the browser build serves them from ort/. */
  wasmPaths?: string;
  numThreads: number;
}

export interface GeneratorSession {
  threads: number;
  /** speech [B × 120 × 33], marking [B × 120 × 3] → motion [B × 120 × 132] in [0, 1]. */
  run(speech: Float32Array, marking: Float32Array, batch: number): Promise<Float32Array>;
  release(): Promise<void>;
}

export class ModelLoadError extends Error {
  override name = 'ModelLoadError';
}

let configuredThreads: number | null = null;

export async function createGeneratorSession(bytes: Uint8Array, opts: SessionOptions): Promise<GeneratorSession> {
  // ORT reads env.wasm once, at its first session; keep the first setting.
  if (configuredThreads === null) {
    ort.env.wasm.numThreads = opts.numThreads;
    if (opts.wasmPaths) ort.env.wasm.wasmPaths = opts.wasmPaths;
    configuredThreads = opts.numThreads;
  }
  let session: ort.InferenceSession;
  try {
    session = await ort.InferenceSession.create(bytes, { executionProviders: ['wasm'], graphOptimizationLevel: 'all' });
  } catch (e) {
    throw new ModelLoadError(`The model file could not be loaded (${(e as Error).message ?? e}). It may be truncated or not an ONNX file: re-export it with \`python -m s2m.export\`.`);
  }
  const [inSpeech, inMarking] = generatorIO.inputs.map((i) => i.name);
  const outName = generatorIO.outputs[0].name;
  for (const n of [inSpeech, inMarking]) {
    if (!session.inputNames.includes(n)) throw new ModelLoadError(`The model has no input named "${n}" (it has ${session.inputNames.join(', ')}). Export it with \`python -m s2m.export\`.`);
  }
  if (!session.outputNames.includes(outName)) throw new ModelLoadError(`The model has no output named "${outName}".`);
  return {
    threads: configuredThreads,
    async run(speech, marking, batch) {
      const feeds = {
        [inSpeech]: new ort.Tensor('float32', speech, [batch, WINDOW, SPEECH_DIM]),
        [inMarking]: new ort.Tensor('float32', marking, [batch, WINDOW, PEOPLE]),
      };
      const out = await session.run(feeds);
      const t = out[outName];
      const data = t.data as Float32Array;
      if (data.length !== batch * WINDOW * MOTION_DIM) throw new ModelLoadError(`The model's output has shape [${t.dims.join(', ')}], expected [${batch}, ${WINDOW}, ${MOTION_DIM}].`);
      return data;
    },
    release: () => session.release(),
  };
}
