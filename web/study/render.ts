/**
 * Pre-rendered stimuli (npm run study -- render FOLDER, scripts/study-render.mjs): each condition's motion on the
 * participant page's stage, camera and avatars, recorded in real time to a silent WebM (the page plays the clip's
 * audio beside it, as it does for the live stages). It reads the researcher's spec and stimuli under their real
 * condition ids (/admin/spec.json, /admin/stimuli/…), so it needs the study password; the participant page sees
 * only the blinded names.
 */
import { setWebmDuration } from '../../src/formats/webm';
import type { MotionClip } from '../../src/motion/clip';
import { rasterizeMarking } from '../../src/motion/marking';
import { Stage } from '../../src/stage/stage';
import type { Clip, Spec } from './api';

/** The researcher's spec (admin/spec.json): each clip's files under the real condition ids. */
type FullSpec = Omit<Spec, 'clips'> & { clips: (Clip & { motion: Record<string, string> })[] };

import { addLife, specLife } from './life';

const canvas = document.getElementById('stage') as HTMLCanvasElement;
const stage = new Stage(canvas);
stage.resize(canvas.width, canvas.height);
stage.setCamera('overview');

async function render(clipId: string, condition: string): Promise<number[]> {
  const r = await fetch('admin/spec.json');
  if (!r.ok)
    throw new Error(
      `the researcher's spec needs the study password (HTTP ${r.status}): open this page with it (HTTP Basic)`,
    );
  const spec = (await r.json()) as FullSpec;
  const clip = spec.clips.find((c) => c.id === clipId);
  if (!clip) throw new Error(`no clip ${clipId}`);
  const data = new Float32Array(await (await fetch(`admin/${clip.motion[condition]}`)).arrayBuffer());
  const marking = rasterizeMarking(clip.marking, clip.frames);
  const motion: MotionClip = { frames: clip.frames, data, marking };
  await addLife(`admin/${clip.audio}`, marking, [motion]); // the faces, as the participant page shows them
  stage.setLifeToggles(specLife(spec.life));
  stage.setMotion(motion);
  const mime = ['video/webm;codecs=vp9', 'video/webm;codecs=vp8'].find((m) => MediaRecorder.isTypeSupported(m));
  if (!mime) throw new Error('this browser cannot record WebM (MediaRecorder with VP8/VP9)');
  // Recordings are retried: on a loaded machine MediaRecorder has been seen to hand back no WebM at all.
  let last = '';
  for (let attempt = 1; attempt <= 3; attempt++) {
    const { bytes, frames } = await record(clip.seconds, mime);
    try {
      return Array.from(setWebmDuration(bytes, clip.seconds));
    } catch (e) {
      last = `attempt ${attempt}: ${(e as Error).message} (${bytes.length} bytes from ${frames} frames drawn)`;
      console.warn(`recording ${clipId}/${condition} again: ${last}`);
    }
  }
  throw new Error(
    `the browser recorded no usable WebM for ${clipId}/${condition} in 3 tries (${last}); the machine may be too busy: run render again`,
  );
}

/**
 * The stage played in real time into a WebM. The canvas stream captures a frame only when asked (frame rate 0,
 * requestFrame after each draw), so every drawn frame is in the video and none is taken before the first draw.
 */
async function record(seconds: number, mime: string): Promise<{ bytes: Uint8Array; frames: number }> {
  stage.invalidate();
  stage.render(0);
  const stream = canvas.captureStream(0);
  const track = stream.getVideoTracks()[0] as CanvasCaptureMediaStreamTrack;
  const rec = new MediaRecorder(stream, { mimeType: mime, videoBitsPerSecond: 3_000_000 });
  const chunks: Blob[] = [];
  rec.ondataavailable = (e) => e.data.size && chunks.push(e.data);
  const stopped = new Promise<void>((r) => (rec.onstop = () => r()));
  rec.start(250);
  let frames = 0;
  const t0 = performance.now();
  await new Promise<void>((resolve) => {
    const tick = () => {
      const t = (performance.now() - t0) / 1000;
      stage.render(Math.min(t, seconds));
      track.requestFrame();
      frames++;
      if (t >= seconds) resolve();
      else requestAnimationFrame(tick);
    };
    tick();
  });
  rec.stop();
  await stopped;
  for (const t of stream.getTracks()) t.stop();
  return { bytes: new Uint8Array(await new Blob(chunks).arrayBuffer()), frames };
}

(window as unknown as { __render: typeof render }).__render = render;
