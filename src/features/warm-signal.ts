/**
 * Speech-like sound for warming the feature Workers up: what a recording puts through every path of the feature
 * code (src/features/extract.ts), so that V8 has optimised those paths before the user's recording arrives.
 * Syllables of voiced harmonics with a gliding F0 (90–260 Hz, men's and women's voices), fricative noise, quiet
 * room noise (frames under YIN's RMS gate) and digital silence (exact zeros, and onsets right after it).
 * Deterministic: the same samples on every call.
 */
export function speechLikeSignal(seconds: number, sampleRate: number): Float32Array {
  const x = new Float32Array(Math.round(seconds * sampleRate));
  let seed = 0x2545f491;
  const rand = () => {
    seed = (Math.imul(seed, 1664525) + 1013904223) >>> 0;
    return seed / 2 ** 32;
  };
  let phase = 0;
  for (let i = 0; i < x.length; ) {
    const kind = rand();
    const n = Math.min(x.length - i, Math.round((0.08 + 0.25 * rand()) * sampleRate));
    if (kind < 0.55) {
      // a voiced syllable: F0 glides from f0 by up to ±30 %, three harmonics under a raised-cosine envelope
      const f0 = 90 + 170 * rand();
      const glide = 0.6 * (rand() - 0.5);
      const amp = 0.05 + 0.3 * rand();
      for (let j = 0; j < n; j++, i++) {
        phase += (2 * Math.PI * f0 * (1 + (glide * j) / n)) / sampleRate;
        const env = 0.5 - 0.5 * Math.cos((2 * Math.PI * j) / n);
        x[i] = amp * env * (Math.sin(phase) + 0.5 * Math.sin(2 * phase) + 0.25 * Math.sin(3 * phase));
      }
    } else if (kind < 0.7) {
      const amp = 0.02 + 0.08 * rand(); // a fricative
      for (let j = 0; j < n; j++, i++) x[i] = amp * (rand() - 0.5);
    } else if (kind < 0.85) {
      for (let j = 0; j < n; j++, i++) x[i] = 1e-4 * (rand() - 0.5); // room noise, under the gate
    } else i += n; // digital silence
  }
  return x;
}
