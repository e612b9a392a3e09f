/** Messages between the page (LiveSession) and live mode's Worker. */
import type { LiveFrames } from './engine';
import type { LiveFace } from './faces';

export type ToLive =
  | {
      type: 'start';
      streams: 1 | 3;
      tick: number;
      /** The AudioContext's rate: the Worker resamples to 16 kHz. */
      sampleRate: number;
      vadModelUrl: string;
      wasmPaths: string;
      /** From WorkerClient.livePort() (S2MClient.workersOf): the generator; its first message is its metadata. */
      generator: MessagePort;
      /** From the capture worklet: { channels: Float32Array[] } per block. */
      audio: MessagePort;
    }
  | { type: 'held'; who: number; down: boolean }
  | { type: 'stop' };

export type FromLive =
  /** warmMs: each warm-up call's time (src/live/warm.ts), before the capture starts. */
  | { type: 'ready'; warmMs: { generator: number[]; vad: number[] } }
  /**
   * t0: the context time of stream frame 0; vadMs: VAD time since the last frames; workMs: the rest of this
   * Worker's time since then (resampling, features, faces).
   */
  | ({ type: 'frames'; vadMs: number; workMs: number; t0: number } & LiveFrames)
  /** The face and idle life of frames just heard (before their motion is generated). */
  | ({ type: 'face' } & LiveFace)
  | { type: 'error'; message: string };

/** What the capture worklet posts to the Worker, one block of each input (participant) at the context's rate. */
export type CaptureBlock = { channels: Float32Array[]; t: number };
