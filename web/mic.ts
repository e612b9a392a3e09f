/**
 * Recording a conversation from the microphone (MediaRecorder, Opus in WebM
 * or whatever the browser records), with live marking: keys 1/2/3 held while
 * recording become segments of the recording's own timeline.
 */
import type { Segment } from '../src/motion/marking';

export interface Recording {
  bytes: ArrayBuffer;
  type: string;
  seconds: number;
  segments: Segment[];
}

export class MicRecorder {
  private rec: MediaRecorder | null = null;
  private stream: MediaStream | null = null;
  private chunks: Blob[] = [];
  private t0 = 0;
  private held = new Map<number, number>();
  private segs: Segment[] = [];
  private readonly onKey = (e: KeyboardEvent) => this.key(e);

  get recording(): boolean {
    return this.rec !== null;
  }
  get elapsed(): number {
    return this.rec ? (performance.now() - this.t0) / 1000 : 0;
  }
  /** Speakers whose key is held now. */
  get speaking(): number[] {
    return [...this.held.keys()];
  }

  async start(): Promise<void> {
    if (!navigator.mediaDevices?.getUserMedia)
      throw new Error(
        'This browser cannot record audio here (no microphone access; the page must be served over https or from localhost).',
      );
    try {
      this.stream = await navigator.mediaDevices.getUserMedia({
        audio: { echoCancellation: false, noiseSuppression: false, autoGainControl: false },
      });
    } catch (e) {
      const name = (e as DOMException).name;
      throw new Error(
        name === 'NotAllowedError'
          ? 'Microphone access was denied. Allow it for this site (the camera/microphone icon in the address bar) and press Record again.'
          : name === 'NotFoundError'
            ? 'No microphone was found. Connect one and press Record again.'
            : `The microphone could not be opened (${name}: ${(e as Error).message}).`,
      );
    }
    const mime =
      ['audio/webm;codecs=opus', 'audio/ogg;codecs=opus', 'audio/webm', 'audio/mp4'].find((m) =>
        MediaRecorder.isTypeSupported(m),
      ) ?? '';
    this.rec = new MediaRecorder(this.stream, mime ? { mimeType: mime } : undefined);
    this.chunks = [];
    this.segs = [];
    this.held.clear();
    this.rec.ondataavailable = (e) => e.data.size && this.chunks.push(e.data);
    this.rec.start(500);
    this.t0 = performance.now();
    window.addEventListener('keydown', this.onKey, true);
    window.addEventListener('keyup', this.onKey, true);
  }

  async stop(): Promise<Recording> {
    const rec = this.rec!;
    const seconds = this.elapsed;
    for (const who of [...this.held.keys()]) this.release(who, seconds);
    const stopped = new Promise<void>((r) => (rec.onstop = () => r()));
    rec.stop();
    await stopped;
    for (const t of this.stream?.getTracks() ?? []) t.stop();
    window.removeEventListener('keydown', this.onKey, true);
    window.removeEventListener('keyup', this.onKey, true);
    this.rec = null;
    const blob = new Blob(this.chunks, { type: rec.mimeType || 'audio/webm' });
    return { bytes: await blob.arrayBuffer(), type: blob.type, seconds, segments: this.segs };
  }

  private key(e: KeyboardEvent): void {
    if (!['1', '2', '3'].includes(e.key) || e.ctrlKey || e.metaKey || e.altKey) return;
    e.preventDefault();
    e.stopPropagation();
    const who = Number(e.key) - 1;
    if (e.type === 'keydown' && !e.repeat && !this.held.has(who)) this.held.set(who, this.elapsed);
    else if (e.type === 'keyup') this.release(who, this.elapsed);
  }

  private release(who: number, t: number): void {
    const t0 = this.held.get(who);
    this.held.delete(who);
    if (t0 !== undefined && t - t0 >= 0.1) this.segs.push({ start: t0, end: t, who });
  }
}
