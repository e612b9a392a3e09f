/**
 * Audio capture for live mode: one AudioWorkletNode with an input per participant, so the three streams are
 * sampled by one clock and stay aligned; blocks go straight to live mode's Worker over a MessagePort (no trip
 * through a page that may be busy or hidden). The processor's source is inline (a Blob URL): nothing to host.
 */
const PROCESSOR = `
class S2MCapture extends AudioWorkletProcessor {
  constructor(o) {
    super();
    this.n = o.processorOptions.inputs;
    this.block = o.processorOptions.block;
    this.buf = Array.from({ length: this.n }, () => new Float32Array(this.block + 128));
    this.fill = 0;
    this.out = null;
    this.port.onmessage = (e) => { this.out = e.data.port; };
  }
  process(inputs) {
    let len = 128;
    for (let p = 0; p < this.n; p++) {
      const chans = inputs[p] || [];
      if (chans.length) len = chans[0].length;
      const b = this.buf[p];
      for (let i = 0; i < len; i++) {
        let s = 0;
        for (const c of chans) s += c[i];
        b[this.fill + i] = chans.length ? s / chans.length : 0;
      }
    }
    this.fill += len;
    if (this.fill >= this.block) {
      if (this.out) this.out.postMessage({ channels: this.buf.map((b) => b.slice(0, this.fill)), t: currentTime + (len - this.fill) / sampleRate });
      this.fill = 0;
    }
    return true;
  }
}
registerProcessor('s2m-capture', S2MCapture);
`;

export interface Capture {
  ctx: AudioContext;
  node: AudioWorkletNode;
  sources: MediaStreamAudioSourceNode[];
  close(): Promise<void>;
}

/** Capture `streams` (one per input) in `ctx`; blocks of ~10 ms go to `port`. */
export async function startCapture(ctx: AudioContext, streams: MediaStream[], port: MessagePort): Promise<Capture> {
  const url = URL.createObjectURL(new Blob([PROCESSOR], { type: 'text/javascript' }));
  try {
    await ctx.audioWorklet.addModule(url);
  } finally {
    URL.revokeObjectURL(url);
  }
  const block = Math.max(128, Math.round(ctx.sampleRate / 100 / 128) * 128);
  const node = new AudioWorkletNode(ctx, 's2m-capture', {
    numberOfInputs: streams.length,
    numberOfOutputs: 1,
    outputChannelCount: [1],
    processorOptions: { inputs: streams.length, block },
  });
  node.port.postMessage({ port }, [port]);
  const sources = streams.map((s, i) => {
    const src = ctx.createMediaStreamSource(s);
    src.connect(node, 0, i);
    return src;
  });
  const mute = ctx.createGain();
  mute.gain.value = 0;
  node.connect(mute).connect(ctx.destination); // pulled by the graph, heard by no one
  // Without a user gesture the browser may hold the context suspended: resume() then waits for one (the session
  // says so), so it is not awaited past a second.
  if (ctx.state !== 'running') await Promise.race([ctx.resume(), new Promise((r) => setTimeout(r, 1000))]);
  return {
    ctx,
    node,
    sources,
    async close() {
      for (const s of sources) s.disconnect();
      node.port.postMessage({ port: null });
      node.disconnect();
      mute.disconnect();
    },
  };
}
