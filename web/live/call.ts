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

export async function simulateCall(urls: string[], loops = 1): Promise<SimulatedCall> {
  const ctx = new AudioContext();
  const buffers = await Promise.all(urls.map((u) => decode(ctx, u)));
  const a = new RTCPeerConnection();
  const b = new RTCPeerConnection();
  a.onicecandidate = (e) => e.candidate && void b.addIceCandidate(e.candidate);
  b.onicecandidate = (e) => e.candidate && void a.addIceCandidate(e.candidate);
  const remote: MediaStream[] = [];
  const arrived = new Promise<void>((resolve) => {
    b.ontrack = (e) => {
      remote.push(new MediaStream([e.track]));
      if (remote.length === buffers.length) resolve();
    };
  });
  const dests = buffers.map(() => ctx.createMediaStreamDestination());
  for (const d of dests) a.addTrack(d.stream.getAudioTracks()[0], d.stream);
  await a.setLocalDescription();
  await b.setRemoteDescription(a.localDescription!);
  await b.setLocalDescription();
  await a.setRemoteDescription(b.localDescription!);
  await arrived;
  // Chromium delivers a remote track's audio to Web Audio only while a media element plays it (muted is enough).
  const sinks = remote.map((s) => {
    const el = new Audio();
    el.muted = true;
    el.srcObject = s;
    void el.play().catch(() => undefined);
    return el;
  });
  const seconds = Math.max(...buffers.map((x) => x.duration));
  let sources: AudioBufferSourceNode[] = [];
  const play = (): number => {
    const when = ctx.currentTime + 0.1;
    sources = buffers.map((buf, i) => {
      const src = ctx.createBufferSource();
      src.buffer = buf;
      src.loop = loops > 1;
      if (loops > 1) src.loopEnd = seconds;
      src.connect(dests[i]);
      src.start(when);
      if (loops > 1) src.stop(when + loops * seconds);
      return src;
    });
    return performance.now() + (when - ctx.currentTime) * 1000;
  };
  return {
    streams: remote,
    play,
    seconds: seconds * loops,
    close() {
      for (const s of sources)
        try {
          s.stop(); // throws if its scheduled stop (a looped call's end) was already set
        } catch {
          s.disconnect();
        }
      for (const el of sinks) el.srcObject = null;
      a.close();
      b.close();
      void ctx.close();
    },
  };
}
