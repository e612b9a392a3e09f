/**
 * A take's noise: the third generator input of models whose metadata states sizes.noise > 0
 * (contracts/generator-io.json `noise`). Twin of export/s2m/shared/noise.py, pinned by tests/vectors/noise.json.
 * Channel c at absolute frame t, for the take's seed: knots every `knotFrames` frames, linear between them, each knot
 * the sum of four hashed uniforms scaled to unit variance. 32-bit integer hashing and float64 arithmetic give the
 * same bits as the Python twin; a frame's noise depends on its absolute frame only, so overlapping windows agree.
 */
import { generatorIO } from '../contracts';

const { knotFrames: KNOT, hash: H } = generatorIO.noise;

/** murmur3's 32-bit finaliser. */
function fmix32(h: number): number {
  h ^= h >>> 16;
  h = Math.imul(h, 0x85ebca6b);
  h ^= h >>> 13;
  h = Math.imul(h, 0xc2b2ae35);
  return (h ^ (h >>> 16)) >>> 0;
}

/** Knot j of channel c for take `seed`: mean 0, variance 1. */
export function knot(seed: number, c: number, j: number): number {
  const base = Math.imul(seed >>> 0, H.seed) ^ Math.imul(c, H.channel) ^ Math.imul(j, H.knot);
  let sum = 0;
  for (let r = 0; r < 4; r++) sum += fmix32(base ^ Math.imul(r, H.draw)) / 2 ** 32;
  return (sum - 2) * Math.sqrt(3);
}

/** Noise of absolute frames [first, first + count) into out [count × channels] from `offset` on. */
export function noiseFrames(
  seed: number,
  channels: number,
  first: number,
  count: number,
  out: Float32Array = new Float32Array(count * channels),
  offset = 0,
): Float32Array {
  if (first < 0 || !Number.isInteger(first)) throw new Error(`noise frames start at ${first}: frames count from 0`);
  for (let c = 0; c < channels; c++) {
    let j = -1;
    let a = 0;
    let b = 0;
    for (let i = 0; i < count; i++) {
      const t = first + i;
      const k = Math.floor(t / KNOT);
      if (k !== j) {
        j = k;
        a = knot(seed, c, k);
        b = knot(seed, c, k + 1);
      }
      const f = (t % KNOT) / KNOT;
      out[offset + i * channels + c] = (1 - f) * a + f * b;
    }
  }
  return out;
}
