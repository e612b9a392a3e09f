import { CHANNELS, jointOffset, layout, MOTION_DIM, PEOPLE } from '../contracts';

/**
 * Continuous joining of sliding generator windows. Each tick the generator sees the last WINDOW frames and its
 * window's newest `count` frames are appended. The window's frame just before them rarely equals the pose already
 * shown there (every window re-imagines its past), so the difference at the seam is added to the new frames and
 * decays with time constant `tau` frames (inertialization, as game engines blend animations): the shown motion is
 * continuous and converges on the model's. Its twin offline is Algorithm 1 / the crossfade (src/post/concat.ts),
 * which can look ahead; live cannot.
 *
 * `tau` may differ per channel. The newest rows of a window are its least certain (no speech after them), and a
 * frame's pose changes as later windows see more: a slow decay keeps re-applying the edge's old guess, which for the
 * listeners' gaze meant turning to a new speaker 1.8–4.5 s late instead of 0.6–0.9 s (measured offline on the
 * sample with live marking and the bundled generator, tau 6). Eyes and head move in fast shifts anyway, so they get
 * a short tau and the body keeps a smooth one (liveTaus).
 */
export class LiveJoiner {
  private last: Float32Array | null = null; // the pose shown at the newest frame
  private readonly taus: Float64Array;

  constructor(
    readonly channels: number,
    tau: number | ArrayLike<number> = 6,
  ) {
    this.taus = typeof tau === 'number' ? new Float64Array(channels).fill(tau) : Float64Array.from(tau);
    if (this.taus.length !== channels)
      throw new Error(`LiveJoiner: ${this.taus.length} time constants for ${channels} channels`);
  }

  /**
   * win: [W × C] a window's output; its rows [W − count, W) are the new frames and row W − count − 1 the one that
   * covers the newest frame shown. Returns the new frames, [count × C].
   */
  append(win: Float32Array, count: number): Float32Array {
    const C = this.channels;
    const W = win.length / C;
    if (count < 1 || count >= W) throw new Error(`LiveJoiner: ${count} new frames of a ${W}-frame window`);
    const seam = W - count - 1;
    const out = new Float32Array(count * C);
    for (let j = 0; j < count; j++) {
      for (let c = 0; c < C; c++) {
        const offset = this.last ? (this.last[c] - win[seam * C + c]) * Math.exp(-(j + 1) / this.taus[c]) : 0;
        out[j * C + c] = win[(seam + 1 + j) * C + c] + offset;
      }
    }
    this.last = out.slice((count - 1) * C, count * C);
    return out;
  }
}

/** Live mode's time constants (frames) for the 132 channels: 1 for each person's gaze, head and neck, 6 for the rest. */
export function liveTaus(): Float64Array {
  const t = new Float64Array(MOTION_DIM).fill(6);
  const size = (n: string) => layout.joints.find((j) => j.name === n)?.axes.length ?? 0;
  const fast = ['gaze', 'head', 'neck'].map((n) => [jointOffset(n), jointOffset(n) + size(n)] as const);
  for (let p = 0; p < PEOPLE; p++) for (const [a, b] of fast) t.fill(1, p * CHANNELS + a, p * CHANNELS + b);
  return t;
}
