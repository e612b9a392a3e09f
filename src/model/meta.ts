/** Model metadata (<name>.json beside <name>.onnx): types and validation (twin: export/s2m/shared/meta.py). */
import {
  allChannelNames,
  type FeatureConfig,
  generatorIO,
  MOTION_DIM,
  type ModelVariant,
  metaFormat,
  type PostConfig,
  SPEECH_DIM,
} from '../contracts';

export interface ModelMeta {
  format: string;
  name: string;
  trained: boolean;
  /** float32 as exported, or int8 (python -m s2m.tools.quantize). */
  variant: ModelVariant;
  /** The .onnx file this metadata describes: its size and SHA-256 (checked before the model is loaded). */
  onnxBytes: number;
  onnxSha256: string;
  preset: string;
  /** The generator's configuration; `arch` names its structure (contracts/model-meta.json `structures`). */
  sizes: Record<string, number | string | boolean>;
  features: FeatureConfig;
  featureStats: { mean: number[]; std: number[] };
  layout: { channels: string[]; eulerOrder: string; units: string };
  motionRange: { min: number[]; max: number[] };
  io: { windowFrames: number; inferenceHop: number };
  post: PostConfig;
  training: Record<string, unknown> & { data?: string };
  metrics: Record<string, unknown>;
  commit: string;
  createdAt: string;
}

/** A metadata problem; `code` names which (the same codes as export/s2m/shared/meta.py, pinned by
 * tests/vectors/meta-validation.json). */
export class ModelMetaError extends Error {
  override name = 'ModelMetaError';
  constructor(
    message: string,
    readonly code = '',
  ) {
    super(message);
  }
}

/**
 * Throws ModelMetaError unless bytes are the .onnx file the metadata describes (size, then SHA-256): a truncated
 * download, or another model or variant saved under this name, is refused by name before onnxruntime sees it.
 * Twin: meta.check_model_file in export/s2m/shared/meta.py.
 */
export async function checkModelFile(meta: ModelMeta, bytes: Uint8Array, source: string): Promise<void> {
  const fix =
    'Download or copy it again, or export the model and its metadata together (`python -m s2m.model.export`).';
  if (bytes.byteLength !== meta.onnxBytes)
    throw new ModelMetaError(
      `${source} is ${bytes.byteLength} bytes but its metadata describes a ${meta.variant} model of ${meta.onnxBytes} bytes (a truncated file, or another model or variant). ${fix}`,
    );
  const digest = new Uint8Array(await crypto.subtle.digest('SHA-256', bytes as Uint8Array<ArrayBuffer>));
  const hex = Array.from(digest, (b) => b.toString(16).padStart(2, '0')).join('');
  if (hex !== meta.onnxSha256)
    throw new ModelMetaError(
      `${source} is not the ${meta.variant} model its metadata describes (SHA-256 differs: another model or variant under this name). ${fix}`,
    );
}

/** Throws unless sizes.arch is a known generator structure and states the sizes that structure needs. */
function checkStructure(sizes: ModelMeta['sizes'], source: string, fix: string): void {
  const arch = String(sizes?.arch ?? 's2m');
  const known = Object.keys(metaFormat.structures).filter((k) => !k.startsWith('$'));
  if (!known.includes(arch)) {
    throw new ModelMetaError(
      `${source}: sizes.arch is ${JSON.stringify(arch)}, a generator structure this app does not know (${known.sort().join(', ')}). ${fix}`,
      'arch',
    );
  }
  const lacking = metaFormat.structures[arch].filter((k) => {
    const v = sizes[k];
    return !(typeof v === 'number' && Number.isInteger(v) && v > 0);
  });
  if (lacking.length) {
    throw new ModelMetaError(
      `${source}: sizes lacks ${lacking.join(', ')} (positive integers), which a ${JSON.stringify(arch)} generator needs. ${fix}`,
      'sizes',
    );
  }
}

/** Throws unless a causal generator states its lookahead (contracts/model-meta.json `causal`). */
function checkCausal(sizes: ModelMeta['sizes'], source: string, fix: string): void {
  const causal = sizes?.causal === undefined ? false : sizes.causal;
  if (typeof causal !== 'boolean')
    throw new ModelMetaError(
      `${source}: sizes.causal is ${JSON.stringify(causal)}; it must be true or false. ${fix}`,
      'causal',
    );
  const arch = String(sizes.arch ?? 's2m');
  if (causal && !metaFormat.causal.structures.includes(arch))
    throw new ModelMetaError(
      `${source}: sizes.causal is true for a ${JSON.stringify(arch)} generator, which is not built causal (only ${metaFormat.causal.structures.join(', ')}). ${fix}`,
      'causal',
    );
  const ahead = sizes.lookahead;
  const most = metaFormat.causal.maxLookahead;
  if (causal && !(typeof ahead === 'number' && Number.isInteger(ahead) && ahead >= 0 && ahead <= most))
    throw new ModelMetaError(
      `${source}: sizes.lookahead is ${JSON.stringify(ahead)}; a causal generator must state the frames it sees ahead as an integer from 0 to ${most}. ${fix}`,
      'lookahead',
    );
}

/** Throws unless sizes.noise, the channels of a take's noise input, is valid (contracts/model-meta.json `noise`). */
function checkNoise(sizes: ModelMeta['sizes'], source: string, fix: string): void {
  const n = sizes.noise === undefined ? 0 : sizes.noise;
  const most = generatorIO.noise.maxChannels;
  if (!(typeof n === 'number' && Number.isInteger(n) && n >= 0 && n <= most))
    throw new ModelMetaError(
      `${source}: sizes.noise is ${JSON.stringify(n)}; it must be the noise input's channels, an integer from 0 to ${most}. ${fix}`,
      'noise',
    );
  const arch = String(sizes.arch ?? 's2m');
  if (n && !metaFormat.noise.structures.includes(arch))
    throw new ModelMetaError(
      `${source}: sizes.noise is ${n} for a ${JSON.stringify(arch)} generator, which takes no noise input (only ${metaFormat.noise.structures.join(', ')}). ${fix}`,
      'noise',
    );
}

/** The channels of the model's noise input (0: it takes none; its motion is a function of the speech). */
export function noiseChannels(meta: ModelMeta): number {
  return Number(meta.sizes.noise ?? 0);
}

/** Frames after the newest frame heard that live mode waits for: a causal generator's lookahead, else 0 (a
 * 'same'-padded generator's frames all see beyond the window's edge; its last frame is the least bad). */
export function liveLookahead(meta: ModelMeta): number {
  return meta.sizes.causal === true ? Number(meta.sizes.lookahead) : 0;
}

/** Returns the metadata typed, or throws ModelMetaError saying what is wrong and what to do. */
export function validateMeta(raw: unknown, source = 'model metadata'): ModelMeta {
  const fix = 'Re-export the model with `python -m s2m.model.export`.';
  if (typeof raw !== 'object' || raw === null || Array.isArray(raw))
    throw new ModelMetaError(`${source} is not a JSON object. ${fix}`, 'object');
  const m = raw as Record<string, unknown>;
  if (m.format !== metaFormat.format) {
    throw new ModelMetaError(
      `${source} has format ${JSON.stringify(m.format)}; this app reads ${JSON.stringify(metaFormat.format)}. ${fix}`,
      'format',
    );
  }
  const missing = metaFormat.required.filter((k) => !(k in m));
  if (missing.length) throw new ModelMetaError(`${source} lacks ${missing.join(', ')}. ${fix}`, 'missing');
  const meta = m as unknown as ModelMeta;
  if (!metaFormat.variants.includes(meta.variant))
    throw new ModelMetaError(
      `${source} has variant ${JSON.stringify(meta.variant)}; this app runs ${metaFormat.variants.join(' or ')}. ${fix}`,
      'variant',
    );
  if (typeof meta.onnxSha256 !== 'string' || !/^[0-9a-f]{64}$/.test(meta.onnxSha256))
    throw new ModelMetaError(
      `${source}: onnxSha256 must be the 64 hex digits of the .onnx file's SHA-256. ${fix}`,
      'sha',
    );
  if (!Number.isInteger(meta.onnxBytes) || meta.onnxBytes <= 0)
    throw new ModelMetaError(`${source}: onnxBytes must be the .onnx file's size in bytes. ${fix}`, 'bytes');
  checkStructure(meta.sizes, source, fix);
  checkCausal(meta.sizes, source, fix);
  checkNoise(meta.sizes, source, fix);
  const names = allChannelNames();
  const ch = meta.layout?.channels;
  if (!Array.isArray(ch) || ch.length !== names.length || ch.some((c, i) => c !== names[i])) {
    throw new ModelMetaError(
      `${source}: its motion layout differs from the one this app animates (contracts/motion-layout.json). ${fix}`,
      'layout',
    );
  }
  if (meta.featureStats?.mean?.length !== SPEECH_DIM || meta.featureStats?.std?.length !== SPEECH_DIM) {
    throw new ModelMetaError(`${source}: featureStats must hold ${SPEECH_DIM} means and stds. ${fix}`, 'feature-stats');
  }
  if (meta.featureStats.std.some((s) => typeof s !== 'number' || !(s > 0)))
    throw new ModelMetaError(`${source}: a feature std is not positive. ${fix}`, 'std');
  if (meta.motionRange?.min?.length !== MOTION_DIM || meta.motionRange?.max?.length !== MOTION_DIM) {
    throw new ModelMetaError(
      `${source}: motionRange must hold ${MOTION_DIM} minima and maxima. ${fix}`,
      'motion-range',
    );
  }
  return meta;
}
