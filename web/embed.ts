/**
 * The smallest embedding of S2M-Net Web (web/embed.html): audio + who speaks
 * when → motion → three avatars following an <audio> element. The modules are
 * the app's own (src/); a conferencing prototype would pass its own recording
 * and its own speaker segments (e.g. from its per-participant voice activity).
 */

import { decodeAudio } from '../src/audio/decode';
import { S2MClient } from '../src/inference/client';
import type { Segment } from '../src/motion/marking';
import { Stage } from '../src/stage/stage';
import { parseLabels } from '../src/timeline/labels';

const canvas = document.getElementById('stage') as HTMLCanvasElement;
const player = document.getElementById('audio') as HTMLAudioElement;
const status = document.getElementById('status')!;

async function main(): Promise<void> {
  // 1. the generator (ONNX + metadata) in its Workers: models/manifest.json names it
  const client = await S2MClient.create();
  const meta = client.model;
  // 2. a recording and who speaks when (seconds; who = 0, 1, 2)
  const bytes = await (await fetch('samples/conversation.ogg')).arrayBuffer();
  const segments: Segment[] = parseLabels(await (await fetch('samples/conversation.txt')).text());
  const audio = await decodeAudio(bytes, 'conversation.ogg');
  // 3. features (Workers) → marking at 30 fps → motion (windows, Algorithm 1, Savitzky–Golay), with faces
  const recording = await client.prepare(audio.mono16k); // keep it: a marking edit regenerates only what it touches
  const job = recording.generate(segments);
  const clip = await job.done;
  // 4. the stage, driven by the audio clock
  const stage = new Stage(canvas);
  stage.resize(canvas.clientWidth, canvas.clientHeight);
  stage.setMotion(clip); // the clip carries its marking
  player.src = URL.createObjectURL(new Blob([bytes], { type: 'audio/ogg' }));
  const frame = () => {
    stage.render(player.currentTime);
    requestAnimationFrame(frame);
  };
  frame();
  status.textContent = `${clip.frames} frames of motion from ${meta.name} (${meta.trained ? 'trained' : 'untrained'}); press play.`;
  (window as unknown as { __embed: unknown }).__embed = { frames: clip.frames, stage };
}

main().catch((e) => (status.textContent = (e as Error).message));
