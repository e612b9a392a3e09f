/**
 * One recording made ready for generation (`S2MClient.prepare`): its speech features, the generator windows already
 * computed for it (reused when an edit of the marking leaves them unchanged) and the voices its mouths follow.
 * `generate(segments)` is the whole pipeline from who-speaks-when to a motion clip with its face and idle life.
 */
import { S2MUsageError } from '../api/usage-error';
import type { ModelMeta } from '../model/meta';
import type { MotionClip } from '../motion/clip';
import { type Life, lifeFromVoices, mixVoices, type Voices } from '../motion/life';
import { checkSegments, rasterizeMarking, type Segment } from '../motion/marking';
import { WindowCache } from './window-cache';

export interface GenerateOptions {
  /** Each time more of the clip is playable: the motion so far (with the marking it follows), windows done of total. */
  onPartial?: (clip: MotionClip, done: number, total: number) => void;
  /** After batches that did not re-assemble the clip. */
  onProgress?: (done: number, total: number) => void;
  /**
   * The take: which sample of the motion a generator with a noise input gives (an integer from 0 to 2³² − 1; the same
   * take gives the same motion). Default 0; a generator without noise gives one motion for every take.
   */
  take?: number;
  /** Aborting it stops the generation: `done` rejects with an AbortError. */
  signal?: AbortSignal;
}

export interface PrepareOptions {
  /** Feature frames done of total, as the Workers work. */
  onProgress?: (done: number, total: number) => void;
  /** Aborting it rejects the preparation with an AbortError. */
  signal?: AbortSignal;
  /** @internal Features kept from an earlier visit (saved-features.ts): used when they are these samples'. */
  saved?: unknown;
}

/** Throws unless `take` is an integer from 0 to 2³² − 1. */
export function checkTake(take: number): void {
  if (!Number.isInteger(take) || take < 0 || take > 0xffffffff)
    throw new RangeError(
      `The take is ${take}; it must be an integer from 0 to 4294967295 (the same take gives the same motion).`,
    );
}

/** A generation under way. */
export interface Generation {
  /** @internal The inference Workers' request id. */
  id: number;
  /** @internal The marking rasterized at 30 fps [frames × 3] the motion follows (the clip carries it too). */
  marking: Float32Array;
  /** Windows computed now (the rest were reused), of all the recording's windows. */
  computed: number;
  total: number;
  done: Promise<MotionClip>;
  /** Stop it: `done` rejects with an AbortError (as aborting the `signal` does). */
  cancel(): void;
}

/** @internal What a Recording needs from its client (the Workers' page side, WorkerClient, implements it). */
export interface WindowRunner {
  readonly meta: ModelMeta | null;
  run(recording: Recording, cache: WindowCache, marking: Float32Array, opts: GenerateOptions): Generation;
}

/**
 * One recording made ready by `S2MClient.prepare`: keep it, and generate on it as often as the marking or the take
 * changes (only the windows a change touches are computed again).
 */
export class Recording {
  /** @internal Each person's own voice (per-person recordings): their mouth follows it instead of the mix. */
  voices: Voices | null = null;
  private cache: WindowCache | null = null;
  private cacheModel: ModelMeta | null = null;
  private cacheTake = 0;
  private mix: Voices | null = null;

  /** @internal */
  constructor(
    private readonly runner: WindowRunner,
    /** @internal Tells the inference Worker which features it holds. */
    readonly id: number,
    /** @internal Speech features [frames × 33] at 30 fps, of the recording scaled by gainDb to the model's level. */
    readonly features: { frames: number; data: Float32Array; gainDb?: number },
    /** Seconds of audio (segments may not end after it). */
    readonly duration: number,
  ) {}

  /** Motion frames (30 fps) the recording's clips have. */
  get frames(): number {
    return this.features.frames;
  }

  /** How much the recording was scaled (dB) to the level the model was trained at before its features. */
  get gainDb(): number {
    return this.features.gainDb ?? 0;
  }

  /** Motion for who speaks when (seconds; who 0–2); validated first (a MarkingError names the bad segment). */
  generate(segments: Segment[], opts: GenerateOptions = {}): Generation {
    const meta = this.runner.meta;
    if (!meta)
      throw new S2MUsageError('Recording.generate', 'no model is loaded', 'Make the client with S2MClient.create().');
    checkSegments(segments, this.duration);
    const take = opts.take ?? 0;
    checkTake(take);
    if (this.cacheModel !== meta || this.cacheTake !== take || !this.cache) {
      // windows of another model or take are not reused
      this.cache = new WindowCache(this.frames, meta.io.inferenceHop);
      this.cacheModel = meta;
      this.cacheTake = take;
    }
    return this.runner.run(this, this.cache, rasterizeMarking(segments, this.frames), opts);
  }

  /** @internal Face and idle life for `motion` under `marking`: mouths from the own voices where set, else the mix. */
  lifeFor(motion: MotionClip, marking: Float32Array): Life {
    this.mix ??= mixVoices(this.features.data, this.frames);
    return lifeFromVoices(this.voices ?? this.mix, marking, motion.data, motion.frames); // to the shortest of clip, voices and marking
  }
}
