/** Model metadata (<name>.json beside <name>.onnx): types and validation (twin: export/s2m/meta.py). */
import { allChannelNames, metaFormat, MOTION_DIM, SPEECH_DIM, type FeatureConfig } from '../contracts';

export interface ModelMeta {
  format: string;
  name: string;
  trained: boolean;
  preset: string;
  sizes: Record<string, number>;
  features: FeatureConfig;
  featureStats: { mean: number[]; std: number[] };
  layout: { channels: string[]; eulerOrder: string; units: string };
  motionRange: { min: number[]; max: number[] };
  io: { windowFrames: number; inferenceHop: number };
  post: { savgolWindow: number; savgolOrder: number; concatEpsilon: number; overlap: number };
  training: Record<string, unknown> & { data?: string };
  metrics: Record<string, unknown>;
  commit: string;
  createdAt: string;
}

export class ModelMetaError extends Error {
  override name = 'ModelMetaError';
}

/** Returns the metadata typed, or throws ModelMetaError saying what is wrong and what to do. */
export function validateMeta(raw: unknown, source = 'model metadata'): ModelMeta {
  const fix = 'Re-export the model with `python -m s2m.export`.';
  if (typeof raw !== 'object' || raw === null || Array.isArray(raw)) throw new ModelMetaError(`${source} is not a JSON object. ${fix}`);
  const m = raw as Record<string, unknown>;
  if (m.format !== metaFormat.format) {
    throw new ModelMetaError(`${source} has format ${JSON.stringify(m.format)}; this app reads ${JSON.stringify(metaFormat.format)}. ${fix}`);
  }
  const missing = metaFormat.required.filter((k) => !(k in m));
  if (missing.length) throw new ModelMetaError(`${source} lacks ${missing.join(', ')}. ${fix}`);
  const meta = m as unknown as ModelMeta;
  const names = allChannelNames();
  const ch = meta.layout?.channels;
  if (!Array.isArray(ch) || ch.length !== names.length || ch.some((c, i) => c !== names[i])) {
    throw new ModelMetaError(`${source}: its motion layout differs from the one this app animates (contracts/motion-layout.json). ${fix}`);
  }
  if (meta.featureStats?.mean?.length !== SPEECH_DIM || meta.featureStats?.std?.length !== SPEECH_DIM) {
    throw new ModelMetaError(`${source}: featureStats must hold ${SPEECH_DIM} means and stds. ${fix}`);
  }
  if (meta.featureStats.std.some((s) => !(s > 0))) throw new ModelMetaError(`${source}: a feature std is not positive. ${fix}`);
  if (meta.motionRange?.min?.length !== MOTION_DIM || meta.motionRange?.max?.length !== MOTION_DIM) {
    throw new ModelMetaError(`${source}: motionRange must hold ${MOTION_DIM} minima and maxima. ${fix}`);
  }
  return meta;
}

/** What to show the user about the model: name, and "untrained" plainly when it is. */
export function describeModel(meta: ModelMeta): string {
  if (!meta.trained) return `${meta.name} — untrained model (random weights): the motion is not learned from data`;
  return `${meta.name} — trained on ${meta.training.data ?? 'unknown data'}`;
}

