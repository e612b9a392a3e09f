/**
 * The paper's Algorithm 1 (Jin, Deng & Deng 2022, §8): join consecutive
 * generator windows of one interlocutor at their least-different frame.
 *
 * Our reading of its ambiguous parts:
 * - seq1 is the motion joined so far (length L1), seq2 the next window; their
 *   last/first `overlap` (30) frames cover the same time.
 * - minFrame = argmin_i MSE(seq1[L1−30+i], seq2[i]) over i < 30; minDis its MSE
 *   (in the model's normalised [0, 1] units, mean over the interlocutor's 44).
 * - offset = max(floor(minFrame − minDis/ε), 0): a poor match starts the blend
 *   earlier. conPoint = L1 − 30 + offset.
 * - The result keeps every frame at its time: seq1[0:conPoint], then
 *   minFrame − offset frames that interpolate linearly from seq1[conPoint]
 *   toward seq2[minFrame] (which follows them, at its own time), then
 *   seq2[minFrame:]. Its length is L1 + 120 − 30 — 210 for two windows —
 *   so output frame k stays at time k/30 s.
 */

/** Joined motion of one interlocutor, [frames × channels] row-major. */
export interface Series {
  frames: number;
  channels: number;
  data: Float32Array;
}

/**
 * Join window `win` (W frames) into `out` at frame `start`: out holds valid
 * motion up to start + overlap; afterwards up to start + W. Returns the
 * chosen (minFrame, offset) for inspection.
 */
export function joinInto(
  out: Float32Array,
  C: number,
  start: number,
  win: Float32Array,
  overlap: number,
  epsilon: number,
): { minFrame: number; offset: number; minDis: number } {
  const W = win.length / C;
  let minDis = Infinity;
  let minFrame = 0;
  for (let i = 0; i < overlap; i++) {
    let s = 0;
    for (let c = 0; c < C; c++) {
      const d = out[(start + i) * C + c] - win[i * C + c];
      s += d * d;
    }
    const dis = s / C;
    if (dis < minDis) {
      minDis = dis;
      minFrame = i;
    }
  }
  const offset = Math.max(Math.floor(minFrame - minDis / epsilon), 0);
  const conPoint = start + offset;
  const midLen = minFrame - offset;
  for (let j = 1; j < midLen; j++) {
    const u = j / midLen;
    for (let c = 0; c < C; c++) {
      const a = out[conPoint * C + c];
      const b = win[minFrame * C + c];
      out[(conPoint + j) * C + c] = a + (b - a) * u;
    }
  }
  out.set(win.subarray(minFrame * C, W * C), (start + minFrame) * C);
  return { minFrame, offset, minDis };
}

/**
 * The crossfade join (our variant, metadata `post.join: "crossfade"`): over the
 * `overlap` shared frames, out[start + j] = a + (b − a)·(j + 1)/(overlap + 1)
 * with a the motion so far and b the new window; then the window's own frames.
 * Where successive windows disagree by a steady offset (measured: every
 * window settles on its own pose), Algorithm 1 jumps at its least-different
 * frame, which is usually one of the window's first; the crossfade spreads the
 * difference over the whole overlap. Twin: export/s2m/shared/post.py `crossfade_into`.
 */
export function crossfadeInto(out: Float32Array, C: number, start: number, win: Float32Array, overlap: number): void {
  const W = win.length / C;
  for (let j = 0; j < overlap; j++) {
    const u = (j + 1) / (overlap + 1);
    for (let c = 0; c < C; c++) {
      const a = out[(start + j) * C + c];
      out[(start + j) * C + c] = a + (win[j * C + c] - a) * u;
    }
  }
  out.set(win.subarray(overlap * C, W * C), (start + overlap) * C);
}

/** How windows are joined: the paper's Algorithm 1, or the crossfade. */
export type JoinMode = 'algorithm1' | 'crossfade';

/** Join two sequences (Algorithm 1's Frame_Concat). */
export function concatPair(seq1: Series, seq2: Series, overlap: number, epsilon: number): Series {
  return concatenate([seq1, seq2], overlap, epsilon);
}

/** Join a list of windows left to right; window i starts where the previous ends minus `overlap`. */
export function concatenate(
  windows: Series[],
  overlap: number,
  epsilon: number,
  join: JoinMode = 'algorithm1',
): Series {
  if (windows.length === 0) throw new Error('concatenate: no windows');
  const C = windows[0].channels;
  for (const w of windows) {
    if (w.channels !== C) throw new Error('concatenate: channel counts differ');
    if (w.frames < overlap) throw new Error(`concatenate: every window needs at least ${overlap} frames`);
  }
  const frames = windows.reduce((n, w, i) => n + w.frames - (i > 0 ? overlap : 0), 0);
  const out = new Float32Array(frames * C);
  out.set(windows[0].data);
  let end = windows[0].frames;
  for (let i = 1; i < windows.length; i++) {
    if (join === 'crossfade') crossfadeInto(out, C, end - overlap, windows[i].data, overlap);
    else joinInto(out, C, end - overlap, windows[i].data, overlap, epsilon);
    end += windows[i].frames - overlap;
  }
  return { frames, channels: C, data: out };
}
