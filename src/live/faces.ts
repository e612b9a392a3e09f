/**
 * Live faces: the face and idle life (src/motion/life.ts, the same steps as offline) frame by frame as the audio
 * arrives, ahead of the generator, so a mouth opens with the speech heard rather than with the motion shown.
 * With one stream per participant each mouth follows its own stream (its level trackers gate it: a quiet or steady
 * stream stays closed); with one mixed stream, the mix drives whoever holds their key. Blinks are not tied to gaze
 * shifts here (the gaze is generated later).
 */
import { featureConfig, PEOPLE, SPEECH_DIM } from '../contracts';
import { StreamingExtractor } from '../features/extract';
import { FACE_DIM, life, PersonLife } from '../motion/life';

const LEVEL = featureConfig.names.indexOf(life.mouth.levelFeature);
const TILT = featureConfig.names.indexOf(life.mouth.tiltFeature);
const F0 = featureConfig.names.indexOf('f0');

export interface LiveFace {
  /** Index of the first frame (30 fps, from the start of the streams). */
  first: number;
  count: number;
  /** [count × 3 × 7] weights, [count × 3] breath, [count × 3 × 2] saccade degrees. */
  face: Float32Array;
  breath: Float32Array;
  saccade: Float32Array;
}

export class LiveFaces {
  private readonly people = [0, 1, 2].map((p) => new PersonLife(0, p));
  private readonly own: StreamingExtractor[];
  private frames = 0;

  constructor(private readonly streams: 1 | 3) {
    this.own = streams === 3 ? [0, 1, 2].map(() => new StreamingExtractor()) : [];
  }

  /**
   * Next chunk of each participant's stream, and the mix's feature rows it completed (`mixRows` frames) with who
   * holds a key at each (one stream). Returns the frames of face completed by this chunk.
   */
  push(channels: Float32Array[], mix: { frames: number; data: Float32Array }, held: number[][]): LiveFace {
    const rows = this.streams === 3 ? this.own.map((x, p) => x.push(channels[p])) : [mix, mix, mix];
    const count = Math.min(...rows.map((r) => r.frames));
    const out: LiveFace = {
      first: this.frames,
      count,
      face: new Float32Array(count * PEOPLE * FACE_DIM),
      breath: new Float32Array(count * PEOPLE),
      saccade: new Float32Array(count * PEOPLE * 2),
    };
    for (let j = 0; j < count; j++)
      for (let p = 0; p < PEOPLE; p++) {
        const row = rows[p].data.subarray(j * SPEECH_DIM, (j + 1) * SPEECH_DIM);
        const speaking = this.streams === 3 || (held[p][this.frames + j] ?? 0) > 0.5;
        const i = j * PEOPLE + p;
        out.breath[i] = this.people[p].step(
          row[LEVEL],
          row[TILT],
          row[F0] > 0,
          speaking,
          0,
          0,
          out.face,
          i * FACE_DIM,
          out.saccade,
          i * 2,
        );
      }
    this.frames += count;
    return out;
  }
}
