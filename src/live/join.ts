/**
 * Continuous joining of sliding generator windows. Each tick the generator sees the last WINDOW frames and its
 * window's newest `count` frames are appended. The window's frame just before them rarely equals the pose already
 * shown there (every window re-imagines its past), so the difference at the seam is added to the new frames and
 * decays with time constant `tau` frames (inertialization, as game engines blend animations): the shown motion is
 * continuous and converges on the model's. Its twin offline is Algorithm 1 / the crossfade (src/post/concat.ts),
 * which can look ahead; live cannot.
 */
export class LiveJoiner {
  private last: Float32Array | null = null; // the pose shown at the newest frame

  constructor(
    readonly channels: number,
    readonly tau = 6,
  ) {}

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
      const d = this.last ? Math.exp(-(j + 1) / this.tau) : 0;
      for (let c = 0; c < C; c++) {
        const offset = this.last ? this.last[c] - win[seam * C + c] : 0;
        out[j * C + c] = win[(seam + 1 + j) * C + c] + offset * d;
      }
    }
    this.last = out.slice((count - 1) * C, count * C);
    return out;
  }
}
