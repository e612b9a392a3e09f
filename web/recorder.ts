/**
 * WebM video of the stage with the audio: MediaRecorder on the canvas stream
 * plus the <audio> element routed through a MediaStreamDestination, played in
 * real time over [from, to]; the duration is written into the file afterwards
 * (MediaRecorder leaves it out, so players could not seek).
 */
import { setWebmDuration } from '../src/formats/webm';

let graph: { ctx: AudioContext; dest: MediaStreamAudioDestinationNode } | null = null;

function audioGraph(player: HTMLAudioElement) {
  if (!graph) {
    const ctx = new AudioContext();
    const src = ctx.createMediaElementSource(player); // once per element: keep it
    const dest = ctx.createMediaStreamDestination();
    src.connect(ctx.destination);
    src.connect(dest);
    graph = { ctx, dest };
  }
  return graph;
}

export function webmMime(): string | null {
  if (typeof MediaRecorder === 'undefined') return null;
  return (
    ['video/webm;codecs=vp9,opus', 'video/webm;codecs=vp8,opus', 'video/webm'].find((m) =>
      MediaRecorder.isTypeSupported(m),
    ) ?? null
  );
}

export async function recordWebm(
  canvas: HTMLCanvasElement,
  player: HTMLAudioElement,
  from: number,
  to: number,
  onProgress: (f: number) => void,
  signal: AbortSignal,
): Promise<Blob> {
  const mime = webmMime();
  if (!mime)
    throw new Error(
      'This browser cannot record WebM video (no MediaRecorder with VP8/VP9). Use Chrome, Edge or Firefox.',
    );
  const { ctx, dest } = audioGraph(player);
  await ctx.resume();
  const stream = canvas.captureStream(30);
  for (const t of dest.stream.getAudioTracks()) stream.addTrack(t);
  const rec = new MediaRecorder(stream, { mimeType: mime, videoBitsPerSecond: 4_000_000 });
  const chunks: Blob[] = [];
  rec.ondataavailable = (e) => e.data.size && chunks.push(e.data);
  const stopped = new Promise<void>((r) => (rec.onstop = () => r()));
  const rate = player.playbackRate;
  const loop = player.loop;
  player.playbackRate = 1;
  player.loop = false;
  player.pause();
  player.currentTime = from;
  await new Promise((r) => setTimeout(r, 50));
  rec.start(250);
  await player.play();
  await new Promise<void>((resolve) => {
    const tick = () => {
      onProgress(Math.min(1, (player.currentTime - from) / (to - from)));
      if (signal.aborted || player.ended || player.currentTime >= to) resolve();
      else requestAnimationFrame(tick);
    };
    tick();
  });
  player.pause();
  rec.stop();
  await stopped;
  for (const t of stream.getTracks()) if (t.kind === 'video') t.stop();
  player.playbackRate = rate;
  player.loop = loop;
  if (signal.aborted) throw new DOMException('Recording cancelled', 'AbortError');
  const bytes = new Uint8Array(await new Blob(chunks).arrayBuffer());
  return new Blob([setWebmDuration(bytes, to - from) as BlobPart], { type: 'video/webm' });
}
