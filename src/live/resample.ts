/**
 * Streaming sample-rate conversion to the features' 16 kHz: a windowed-sinc (Blackman) low-pass interpolator
 * evaluated at each output instant, over chunks of any size with the same result as one call on the whole signal.
 * Live audio comes at the AudioContext's rate (44.1 or 48 kHz on most devices, anything from 8 kHz up); the
 * cutoff is 0.9 × the lower Nyquist rate, so downsampling does not alias into the MFCC bands.
 *
 * Output n lies at input position n·P/Q (P/Q = fromRate/toRate in lowest terms), so its offset from the input grid
 * takes only Q values: the kernel of each is computed once (a polyphase table, Q × 2·half weights: one for 48 kHz,
 * 160 for 44.1 kHz), and each output sample is a dot product. Rates whose Q would make the table large (above
 * MAX_PHASES) evaluate the kernel per sample, as the table's entries are computed. Evaluated per sample at 48 kHz
 * the kernel's trigonometry took a quarter of a core for three participants.
 */
const HALF_TAPS = 16; // zero crossings on each side of the kernel centre, at the cutoff's rate
const MAX_PHASES = 4096;

const gcd = (a: number, b: number): number => (b === 0 ? a : gcd(b, a % b));

export class StreamResampler {
  private readonly p: number; // output n at input position n·p/q
  private readonly q: number;
  private readonly cutoff: number; // in cycles per input sample ×2 (1 = Nyquist of the input)
  private readonly half: number; // kernel half-width in input samples
  private readonly table: Float64Array | null; // [phase][tap] weights, null: computed per sample
  // input samples [bufStart, bufStart + buf.length); the `half` samples before the stream are silence
  private buf: Float32Array;
  private bufStart: number;
  private next = 0; // index of the next output sample

  constructor(
    readonly fromRate: number,
    readonly toRate: number,
  ) {
    if (!(fromRate > 0 && toRate > 0) || !Number.isInteger(fromRate) || !Number.isInteger(toRate))
      throw new Error(`Cannot resample from ${fromRate} Hz to ${toRate} Hz (whole positive rates only).`);
    const g = gcd(fromRate, toRate);
    this.p = fromRate / g;
    this.q = toRate / g;
    this.cutoff = Math.min(1, toRate / fromRate) * 0.9;
    this.half = Math.ceil(HALF_TAPS / this.cutoff);
    this.buf = new Float32Array(this.half);
    this.bufStart = -this.half;
    this.table = this.q <= MAX_PHASES ? this.phases() : null;
  }

  /** The output samples whose kernel lies inside the input pushed so far. */
  push(chunk: Float32Array): Float32Array {
    if (this.fromRate === this.toRate) return chunk.slice();
    const merged = new Float32Array(this.buf.length + chunk.length);
    merged.set(this.buf);
    merged.set(chunk, this.buf.length);
    this.buf = merged;
    const { p, q, half } = this;
    const end = this.bufStart + this.buf.length;
    // outputs whose last tap floor(n·p/q) + half lies before `end`
    const last = Math.floor(((end - half) * q - 1) / p);
    const out = new Float32Array(Math.max(0, last - this.next + 1));
    for (let j = 0; j < out.length; j++, this.next++) {
      const i = Math.floor((this.next * p) / q);
      out[j] = this.at(i, (this.next * p) % q);
    }
    const keep = Math.floor((this.next * p) / q) - half;
    if (keep > this.bufStart) {
      this.buf = this.buf.slice(keep - this.bufStart);
      this.bufStart = keep;
    }
    return out;
  }

  /** Output at input position i + phase/q: taps i − half + 1 … i + half. */
  private at(i: number, phase: number): number {
    const taps = 2 * this.half;
    const o = i - this.half + 1 - this.bufStart;
    const b = this.buf;
    let s = 0;
    if (this.table) {
      const t = this.table;
      const row = phase * taps;
      for (let k = 0; k < taps; k++) s += b[o + k] * t[row + k];
    } else for (let k = 0; k < taps; k++) s += b[o + k] * this.weight(phase / this.q + this.half - 1 - k);
    return s;
  }

  /** The kernel at distance d (input samples) from the output instant. */
  private weight(d: number): number {
    const c = this.cutoff;
    const u = d / this.half; // −1 … 1 across the kernel
    const w = 0.42 + 0.5 * Math.cos(Math.PI * u) + 0.08 * Math.cos(2 * Math.PI * u);
    const sinc = d === 0 ? 1 : Math.sin(Math.PI * c * d) / (Math.PI * c * d);
    return c * sinc * w;
  }

  private phases(): Float64Array {
    const taps = 2 * this.half;
    const t = new Float64Array(this.q * taps);
    for (let ph = 0; ph < this.q; ph++)
      for (let k = 0; k < taps; k++) t[ph * taps + k] = this.weight(ph / this.q + this.half - 1 - k);
    return t;
  }
}
