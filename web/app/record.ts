/** Recording a conversation from the microphone, marking who speaks with 1/2/3 while it records. */
import { decodeAudio } from '../../src/audio/decode';
import { setWebmDuration } from '../../src/formats/webm';
import { MicRecorder } from '../mic';
import { $ } from './dom';
import { openRecording } from './open-audio';
import { mayReplace } from './replace';
import { state } from './state';
import { clearMessages, errorText, fmtTime, say, setProgress } from './status';

const mic = new MicRecorder();
let ticker = 0;
/** The marking when recording started (the user agreed to replace it then; edits made since are asked about again). */
let agreedTo = '';

function extension(type: string): string {
  return type.includes('ogg') ? 'ogg' : type.includes('mp4') ? 'm4a' : 'webm';
}

async function start(button: HTMLButtonElement): Promise<void> {
  if (!mayReplace('Recording a new conversation')) return;
  agreedTo = JSON.stringify(state.project.segments);
  clearMessages();
  try {
    await mic.start();
  } catch (e) {
    return void say(errorText(e), 'error');
  }
  button.textContent = '■ Stop recording';
  button.classList.add('recording');
  ticker = window.setInterval(() => {
    const who = mic.speaking.map((p) => `P${p + 1}`).join(' + ');
    setProgress(
      -1,
      `Recording… ${fmtTime(mic.elapsed)}${who ? ` — marking ${who}` : ' — hold 1, 2 or 3 to mark who speaks'}`,
    );
  }, 200);
}

async function stop(button: HTMLButtonElement): Promise<void> {
  clearInterval(ticker);
  button.textContent = '● Record';
  button.classList.remove('recording');
  try {
    const r = await mic.stop();
    if (r.type.includes('webm')) {
      // MediaRecorder leaves the duration out; write it so the player can seek (decoded length, not the wall clock)
      const d = await decodeAudio(r.bytes, 'the recording');
      r.bytes = setWebmDuration(new Uint8Array(r.bytes), d.duration).slice().buffer;
    }
    const stamp = new Date().toISOString().slice(0, 19).replace('T', ' ').replace(/:/g, '-');
    const name = `recording ${stamp}.${extension(r.type)}`;
    const ask = JSON.stringify(state.project.segments) !== agreedTo; // marked more while it recorded
    if (!(await openRecording({ name, type: r.type, bytes: r.bytes }, r.segments, ask))) return;
    say(
      r.segments.length
        ? `Recorded ${r.seconds.toFixed(1)} s with ${r.segments.length} marked segments; check them, then press Generate.`
        : `Recorded ${r.seconds.toFixed(1)} s. Now mark who speaks, then press Generate.`,
    );
  } catch (e) {
    setProgress(null, '');
    say(`The recording could not be opened: ${errorText(e)} Your current project is unchanged.`, 'error');
  }
}

export function installRecord(): void {
  const button = $<HTMLButtonElement>('record');
  button.addEventListener('click', () => void (mic.recording ? stop(button) : start(button)));
}
