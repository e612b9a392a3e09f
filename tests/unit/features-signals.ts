/**
 * Test signals for the fast-vs-reference feature tests: every committed 16 kHz
 * feature input, and seeded random and speech-like signals (deterministic).
 */
import { readdirSync } from 'node:fs';
import { readWav } from './wav';

/** Every committed 16 kHz mono WAV that feature vectors are made from. */
export function committedInputs(): { name: string; samples: Float32Array }[] {
  const out: { name: string; samples: Float32Array }[] = [];
  const dir = 'tests/vectors/features';
  for (const f of readdirSync(dir)
    .filter((f) => f.endsWith('.wav'))
    .sort()) {
    const { samples, sampleRate } = readWav(`${dir}/${f}`);
    if (sampleRate !== 16000) throw new Error(`${f}: ${sampleRate} Hz`);
    out.push({ name: f.replace(/\.wav$/, ''), samples });
  }
  const pipe = readWav('tests/vectors/pipeline/audio.wav');
  if (pipe.sampleRate === 16000) out.push({ name: 'pipeline/audio', samples: pipe.samples });
  return out;
}

/** Mulberry32: a small seeded PRNG in [0, 1). */
export function rng(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

function gauss(r: () => number): number {
  return Math.sqrt(-2 * Math.log(1 - r())) * Math.cos(2 * Math.PI * r());
}

/**
 * Speech-like: a glottal pulse train (F0 drifting between f0lo and f0hi)
 * through three formant resonators, syllable-rate amplitude modulation, pauses
 * and breath noise; plus white noise at several levels, so that every regime
 * (silence, near the RMS gate, near the YIN threshold, clipping) occurs.
 */
export function speechLike(seconds: number, seed: number, f0lo = 80, f0hi = 320, gain = 0.3): Float32Array {
  const sr = 16000;
  const r = rng(seed);
  const n = Math.round(seconds * sr);
  const x = new Float32Array(n);
  const formants = [
    [500 + 400 * r(), 80],
    [1200 + 900 * r(), 100],
    [2500 + 600 * r(), 150],
  ];
  const st = formants.map(() => [0, 0]);
  let phase = 0;
  let f0 = f0lo + (f0hi - f0lo) * r();
  let target = f0;
  for (let i = 0; i < n; i++) {
    if (i % 1600 === 0) target = f0lo + (f0hi - f0lo) * r();
    f0 += (target - f0) * 0.001;
    phase += f0 / sr;
    const t = i / sr;
    const syll = Math.max(0, Math.sin(2 * Math.PI * 3.7 * t + 2 * Math.sin(t)));
    const voiced = syll > 0.25 ? 1 : 0;
    let e = 0;
    if (phase >= 1) {
      phase -= 1;
      e = voiced;
    }
    e += 0.02 * gauss(r) * (voiced ? 1 : 3 * syll);
    let y = 0;
    for (let f = 0; f < formants.length; f++) {
      const [fc, bw] = formants[f];
      const rr = Math.exp((-Math.PI * bw) / sr);
      const a1 = 2 * rr * Math.cos((2 * Math.PI * fc) / sr);
      const a2 = -rr * rr;
      const v = e + a1 * st[f][0] + a2 * st[f][1];
      st[f][1] = st[f][0];
      st[f][0] = v;
      y += v * (1 - rr);
    }
    x[i] = gain * syll * y;
  }
  return x;
}

/** A set of seeded signals covering the regimes the features meet. */
export function syntheticSignals(): { name: string; samples: Float32Array }[] {
  const sr = 16000;
  const out: { name: string; samples: Float32Array }[] = [];
  for (const [i, amp] of [1e-4, 2e-3, 3e-3, 5e-3, 0.05, 0.5, 1].entries()) {
    const r = rng(100 + i);
    out.push({ name: `white ${amp}`, samples: Float32Array.from({ length: sr * 2 }, () => amp * (2 * r() - 1)) });
  }
  for (let s = 0; s < 6; s++) out.push({ name: `speech-like ${s}`, samples: speechLike(6, 1 + s) });
  out.push({ name: 'speech-like low', samples: speechLike(4, 7, 60, 110) });
  out.push({ name: 'speech-like high', samples: speechLike(4, 8, 250, 500) });
  out.push({ name: 'speech-like quiet', samples: speechLike(4, 9, 80, 300, 0.01) });
  const loud = speechLike(4, 10, 80, 300, 3);
  for (let i = 0; i < loud.length; i++) loud[i] = Math.max(-1, Math.min(1, loud[i]));
  out.push({ name: 'speech-like clipped', samples: loud });
  // Periodic signals with and without noise, over the whole F0 range and beyond it.
  const r = rng(42);
  for (const f of [55, 60, 61.3, 100, 133.33, 200, 250, 400, 499, 500, 520]) {
    for (const noise of [0, 0.05, 0.4, 1.2]) {
      out.push({
        name: `harmonic ${f} Hz noise ${noise}`,
        samples: Float32Array.from({ length: sr }, (_, i) => {
          const t = i / sr;
          return (
            0.3 *
            (Math.sin(2 * Math.PI * f * t) +
              0.5 * Math.sin(4 * Math.PI * f * t + 1) +
              0.25 * Math.sin(6 * Math.PI * f * t + 2) +
              noise * (2 * r() - 1))
          );
        }),
      });
    }
  }
  // Exactly periodic with an integer period (d(τ) is exactly 0 at the period), DC, impulses, square waves.
  for (const p of [32, 64, 100, 160, 267]) {
    out.push({
      name: `integer period ${p}`,
      samples: Float32Array.from({ length: sr }, (_, i) => ((i % p) / p - 0.5) * 0.4),
    });
  }
  out.push({ name: 'dc', samples: new Float32Array(sr).fill(0.25) });
  out.push({ name: 'dc step', samples: Float32Array.from({ length: sr }, (_, i) => (i > 5000 ? 0.25 : 0)) });
  out.push({ name: 'impulses', samples: Float32Array.from({ length: sr }, (_, i) => (i % 1234 === 0 ? 1 : 0)) });
  out.push({
    name: 'square 150',
    samples: Float32Array.from({ length: sr }, (_, i) => (Math.floor(i / 53) % 2 ? 0.5 : -0.5)),
  });
  out.push({ name: 'silence', samples: new Float32Array(sr) });
  out.push({ name: 'tiny', samples: Float32Array.from({ length: sr }, (_, i) => 1e-30 * Math.sin(i)) });
  return out;
}
