// Piper's VITS voice in onnxruntime-web's WASM build, for s2m/data/engines.py: WASM float arithmetic is the same on
// every CPU, where native onnxruntime picks its kernels per CPU. One thread. Reads one JSON line per utterance
// ({ids: phoneme ids, scales: [noise, length, noise_w]}) on stdin; writes a little-endian uint32 sample count and
// the float32 samples on stdout, in the order asked.
import { readFileSync } from 'node:fs';
import { createInterface } from 'node:readline';
import * as ort from 'onnxruntime-web';

ort.env.wasm.numThreads = 1;
const session = await ort.InferenceSession.create(readFileSync(process.argv[2]));

const lines = createInterface({ input: process.stdin });
for await (const line of lines) {
  if (!line.trim()) continue;
  const { ids, scales } = JSON.parse(line);
  const out = await session.run({
    input: new ort.Tensor('int64', BigInt64Array.from(ids, BigInt), [1, ids.length]),
    input_lengths: new ort.Tensor('int64', BigInt64Array.from([BigInt(ids.length)]), [1]),
    scales: new ort.Tensor('float32', Float32Array.from(scales), [3]),
  });
  const y = Object.values(out)[0].data;
  const head = Buffer.alloc(4);
  head.writeUInt32LE(y.length);
  process.stdout.write(head);
  process.stdout.write(Buffer.from(y.buffer, y.byteOffset, y.byteLength));
}
