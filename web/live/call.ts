/**
 * A simulated three-person call: three recordings (one per participant) played into MediaStreamDestinations,
 * sent through a loopback RTCPeerConnection pair (Opus, as a conferencing app would receive them), and returned as
 * the remote streams. Onset times of each turn come with it, in performance.now() milliseconds.
 */
export interface SimulatedCall {
  streams: MediaStream[];
  /** Start sending the recordings; resolves with performance.now() at which their time 0 is sent. */
  play(): number;
  seconds: number;
  close(): void;
}

async function decode(ctx: AudioContext, url: string): Promise<AudioBuffer> {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url} could not be loaded (HTTP ${r.status}).`);
  return ctx.decodeAudioData(await r.arrayBuffer());
}

/** The two ends of a loopback call and what travels through it. */
interface Loopback {
  a: RTCPeerConnection;
  b: RTCPeerConnection;
  /** Where each recording is played into (sent from `a`). */
  dests: MediaStreamAudioDestinationNode[];
  /** The streams as `b` receives them, one per recording. */
  remote: MediaStream[];
}

/** Connects two peers in the page with `count` audio tracks from a to b; resolves once b has them all. */
async function loopback(ctx: AudioContext, count: number): Promise<Loopback> {
  const a = new RTCPeerConnection();
  const b = new RTCPeerConnection();
  a.onicecandidate = (e) => e.candidate && void b.addIceCandidate(e.candidate);
  b.onicecandidate = (e) => e.candidate && void a.addIceCandidate(e.candidate);
  const remote: MediaStream[] = [];
  const arrived = new Promise<void>((resolve) => {
    b.ontrack = (e) => {
      remote.push(new MediaStream([e.track]));
      if (remote.length === count) resolve();
    };
  });
  const dests = Array.from({ length: count }, () => ctx.createMediaStreamDestination());
  for (const d of dests) a.addTrack(d.stream.getAudioTracks()[0], d.stream);
  await a.setLocalDescription();
  await b.setRemoteDescription(a.localDescription!);
  await b.setLocalDescription();
  await a.setRemoteDescription(b.localDescription!);
  await arrived;
  return { a, b, dests, remote };
}

/** A muted media element playing each stream. */
function mutedSinks(streams: MediaStream[]): HTMLAudioElement[] {
  // Chromium delivers a remote track's audio to Web Audio only while a media element plays it (muted is enough).
  return streams.map((s) => {
    const el = new Audio();
    el.muted = true;
    el.srcObject = s;
    void el.play().catch(() => undefined);
    return el;
  });
}

/** Starts each recording into its destination at `when` (AudioContext time), looped `loops` times over `seconds`. */
function startSources(
  ctx: AudioContext,
  buffers: AudioBuffer[],
  dests: MediaStreamAudioDestinationNode[],
  when: number,
  loops: number,
  seconds: number,
): AudioBufferSourceNode[] {
  return buffers.map((buf, i) => {
    const src = ctx.createBufferSource();
    src.buffer = buf;
    src.loop = loops > 1;
    if (loops > 1) src.loopEnd = seconds;
    src.connect(dests[i]);
    src.start(when);
    src.stop(when + loops * seconds);
    return src;
  });
}

/** Stops the sources, lets go of the sinks and closes both peers and the audio context. */
function closeCall(ctx: AudioContext, call: Loopback, sources: AudioBufferSourceNode[], sinks: HTMLAudioElement[]) {
  for (const s of sources)
    try {
      s.stop(); // throws if its scheduled stop (a looped call's end) was already set
    } catch {
      s.disconnect();
    }
  for (const el of sinks) el.srcObject = null;
  call.a.close();
  call.b.close();
  void ctx.close();
}

/** The call of the recordings at `urls`, each played `loops` times over `length` seconds (default: the longest). */
export async function simulateCall(urls: string[], loops = 1, length?: number): Promise<SimulatedCall> {
  const ctx = new AudioContext();
  const buffers = await Promise.all(urls.map((u) => decode(ctx, u)));
  const call = await loopback(ctx, buffers.length);
  const sinks = mutedSinks(call.remote);
  const seconds = Math.min(length ?? Number.POSITIVE_INFINITY, Math.max(...buffers.map((x) => x.duration)));
  let sources: AudioBufferSourceNode[] = [];
  return {
    streams: call.remote,
    play: (): number => {
      const when = ctx.currentTime + 0.1;
      sources = startSources(ctx, buffers, call.dests, when, loops, seconds);
      return performance.now() + (when - ctx.currentTime) * 1000;
    },
    seconds: seconds * loops,
    close: () => closeCall(ctx, call, sources, sinks),
  };
}
