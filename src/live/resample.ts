/**
 * Streaming sample-rate conversion to the features' 16 kHz: a windowed-sinc (Blackman) low-pass interpolator
 * evaluated at each output instant, over chunks of any size with the same result as one call on the whole signal.
 * Live audio comes at the AudioContext's rate (44.1 or 48 kHz on most devices, anything from 8 kHz up); the
 * cutoff is 0.9 × the lower Nyquist rate, so downsampling does not alias into the MFCC bands.
 */
const HALF_TAPS = 16; // zero crossings on each side of the kernel centre, at the cutoff's rate

export class StreamResampler {
  private readonly step: number; // input samples per output sample
  private readonly cutoff: number; // in cycles per input sample ×2 (1 = Nyquist of the input)
  private readonly half: number; // kernel half-width in input samples
  private buf = new Float32Array(0); // input samples [bufStart, bufStart + buf.length)
  private bufStart = 0;
  private next = 0; // index of the next output sample

  constructor(
    readonly fromRate: number,
    readonly toRate: number,
  ) {
    if (!(fromRate > 0 && toRate > 0)) throw new Error(`Cannot resample from ${fromRate} Hz to ${toRate} Hz.`);
    this.step = fromRate / toRate;
    this.cutoff = Math.min(1, toRate / fromRate) * 0.9;
    this.half = Math.ceil(HALF_TAPS / this.cutoff);
  }

  /** The output samples whose kernel lies inside the input pushed so far. */
  push(chunk: Float32Array): Float32Array {
    if (this.fromRate === this.toRate) return chunk.slice();
    const merged = new Float32Array(this.buf.length + chunk.length);
    merged.set(this.buf);
    merged.set(chunk, this.buf.length);
    this.buf = merged;
    const end = this.bufStart + this.buf.length;
    const out: number[] = [];
    for (;;) {
      const x = this.next * this.step; // the output instant, in input samples
      if (Math.floor(x) + this.half >= end) break;
      out.push(this.at(x));
      this.next++;
    }
    const keep = Math.max(0, Math.floor(this.next * this.step) - this.half);
    if (keep > this.bufStart) {
      this.buf = this.buf.slice(keep - this.bufStart);
      this.bufStart = keep;
    }
    return Float32Array.from(out);
  }

  private at(x: number): number {
    const c = this.cutoff;
    const k0 = Math.floor(x) - this.half + 1;
    let s = 0;
    for (let k = k0; k <= Math.floor(x) + this.half; k++) {
      if (k < 0) continue; // before the stream: silence
      const d = x - k;
      const u = d / this.half; // −1 … 1 across the kernel
      const w = 0.42 + 0.5 * Math.cos(Math.PI * u) + 0.08 * Math.cos(2 * Math.PI * u);
      const sinc = d === 0 ? 1 : Math.sin(Math.PI * c * d) / (Math.PI * c * d);
      s += this.buf[k - this.bufStart] * c * sinc * w;
    }
    return s;
  }
}
