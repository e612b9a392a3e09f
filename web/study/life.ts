/**
 * The face and idle life of a study clip (src/motion/life.ts), as the app shows them: features of the clip's
 * audio, computed once per clip in the page, then each condition's life from its own motion (blinks follow its
 * gaze shifts). A study spec's `life` turns mouths, blinks or breathing off for both stages alike.
 */
import { decodeAudio } from '../../src/audio/decode';
import { extractFeatures } from '../../src/features/extract';
import { atTargetLevel } from '../../src/features/level';
import type { MotionClip } from '../../src/motion/clip';
import { ALL_ON, type LifeToggles, lifeFromFeatures } from '../../src/motion/life';

const features = new Map<string, Promise<Float32Array>>();

async function clipFeatures(url: string): Promise<Float32Array> {
  let f = features.get(url);
  if (!f) {
    f = (async () => {
      const r = await fetch(url);
      if (!r.ok) throw new Error(`a stimulus is missing (${url}, HTTP ${r.status})`);
      const audio = await decodeAudio(await r.arrayBuffer(), url);
      return extractFeatures(atTargetLevel(audio.mono16k).samples).data; // at the model's level, as the app
    })();
    features.set(url, f);
  }
  return f;
}

/** Give each clip its life from the clip's audio and marking. */
export async function addLife(audioUrl: string, marking: Float32Array, clips: MotionClip[]): Promise<void> {
  const f = await clipFeatures(audioUrl);
  for (const c of clips) c.life = lifeFromFeatures(f, marking, c.data, c.frames);
}

/** The spec's toggles (all on where it says nothing). */
export function specLife(life: Partial<LifeToggles> | undefined): LifeToggles {
  return { ...ALL_ON, ...(life ?? {}) };
}
