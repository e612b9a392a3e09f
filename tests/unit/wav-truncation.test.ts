import { describe, expect, it } from 'vitest';
import { wavTruncation } from '../../src/audio/decode';
import { encodeWav } from '../../src/audio/wav';

const wav = (seconds: number) => encodeWav(new Float32Array(Math.round(seconds * 16000)), 16000);

describe('wavTruncation: a WAV cut off is told apart from a whole one', () => {
  it('a whole file is not truncated', () => {
    expect(wavTruncation(wav(2))).toBeNull();
  });
  it('the first 1,000 bytes of a 5 s file announce 5 s and hold 0.03 s', () => {
    const cut = wavTruncation(wav(5).slice(0, 1000));
    expect(cut?.announced).toBeCloseTo(5, 6);
    expect(cut?.present).toBeCloseTo((1000 - 44) / 32000, 6);
  });
  it("streaming writers' placeholder sizes (0, 0x7FFFF000, 0xFFFFFFFF) are not a promise", () => {
    for (const size of [0, 0x7ffff000, 0x7fffffff, 0xffffffff]) {
      const b = wav(1).slice(0, 2000);
      new DataView(b).setUint32(40, size, true);
      expect(wavTruncation(b)).toBeNull();
    }
  });
  it('other containers are not judged', () => {
    expect(wavTruncation(new TextEncoder().encode('OggS and more bytes here').buffer as ArrayBuffer)).toBeNull();
  });
});
