/**
 * MediaRecorder writes WebM without a duration (a live stream: the Segment has
 * "unknown" size and Info has no Duration), so players show no length and
 * seeking fails. `setWebmDuration` inserts Segment ▸ Info ▸ Duration (EBML
 * float64, in TimecodeScale units) and rewrites the sizes it changes.
 */
const ID_SEGMENT = 0x18538067;
const ID_INFO = 0x1549a966;
const ID_DURATION = 0x4489;
const ID_TIMECODE_SCALE = 0x2ad7b1;

interface Vint {
  value: number;
  length: number;
  unknown: boolean;
}

export class WebmError extends Error {
  override name = 'WebmError';
}

function readId(b: Uint8Array, p: number): { id: number; length: number } {
  const first = b[p];
  let length = 1;
  while (length <= 4 && !(first & (0x80 >> (length - 1)))) length++;
  if (length > 4) throw new WebmError(`bad EBML id at byte ${p}`);
  let id = 0;
  for (let i = 0; i < length; i++) id = id * 256 + b[p + i];
  return { id, length };
}

function readSize(b: Uint8Array, p: number): Vint {
  const first = b[p];
  let length = 1;
  while (length <= 8 && !(first & (0x80 >> (length - 1)))) length++;
  if (length > 8) throw new WebmError(`bad EBML size at byte ${p}`);
  let value = first & (0xff >> length);
  let allOnes = value === 0xff >> length;
  for (let i = 1; i < length; i++) {
    value = value * 256 + b[p + i];
    allOnes &&= b[p + i] === 0xff;
  }
  return { value, length, unknown: allOnes };
}

/** An 8-byte EBML size. */
function size8(v: number): Uint8Array {
  const out = new Uint8Array(8);
  let x = v;
  for (let i = 7; i >= 1; i--) {
    out[i] = x % 256;
    x = Math.floor(x / 256);
  }
  out[0] = 0x01;
  return out;
}

function readUint(b: Uint8Array, p: number, n: number): number {
  let v = 0;
  for (let i = 0; i < n; i++) v = v * 256 + b[p + i];
  return v;
}

interface Element {
  id: number;
  start: number; // first byte of the id
  data: number; // first byte of the payload
  end: number; // one past the payload (Infinity-sized elements: the end of the file)
  unknown: boolean;
}

/** The elements in bytes [from, to) of `b`, in order (an unknown-size element is the last). */
function* elements(b: Uint8Array, from: number, to: number): Generator<Element> {
  for (let p = from; p < to; ) {
    const el = readId(b, p);
    const sz = readSize(b, p + el.length);
    const data = p + el.length + sz.length;
    const end = sz.unknown ? b.length : data + sz.value;
    yield { id: el.id, start: p, data, end, unknown: sz.unknown };
    if (sz.unknown) return;
    p = end;
  }
}

/** The Segment and its Info element, or a WebmError saying which is missing. */
function locate(b: Uint8Array): { segment: Element; info: Element } {
  const [header, segment] = [...elements(b, 0, b.length)];
  if (header?.id !== 0x1a45dfa3) throw new WebmError('not a WebM/Matroska file (no EBML header)');
  if (segment?.id !== ID_SEGMENT) throw new WebmError('no Segment after the EBML header');
  for (const el of elements(b, segment.data, segment.end)) if (el.id === ID_INFO) return { segment, info: el };
  throw new WebmError('no Segment Info element found');
}

/** Returns a copy of the WebM with its duration set (seconds). */
export function setWebmDuration(webm: Uint8Array, seconds: number): Uint8Array {
  const { segment, info } = locate(webm);
  let scale = 1_000_000;
  const kept: Uint8Array[] = [];
  for (const c of elements(webm, info.data, info.end)) {
    if (c.id === ID_TIMECODE_SCALE) scale = readUint(webm, c.data, c.end - c.data);
    if (c.id !== ID_DURATION) kept.push(webm.subarray(c.start, c.end));
  }
  const dur = new Uint8Array(11);
  dur.set([0x44, 0x89, 0x88]);
  new DataView(dur.buffer).setFloat64(3, (seconds * 1e9) / scale);
  const body = kept.reduce((n, k) => n + k.length, 0) + dur.length;
  const newInfo = new Uint8Array(4 + 8 + body);
  newInfo.set([0x15, 0x49, 0xa9, 0x66]);
  newInfo.set(size8(body), 4);
  let o = 12;
  for (const k of [...kept, dur]) {
    newInfo.set(k, o);
    o += k.length;
  }
  const before = webm.subarray(segment.data, info.start);
  const after = webm.subarray(info.end);
  const segBody = before.length + newInfo.length + after.length;
  const sizeAt = segment.start + 4; // the Segment id is 4 bytes
  const segSize = segment.unknown ? webm.subarray(sizeAt, segment.data) : size8(segBody);
  const parts = [webm.subarray(0, sizeAt), segSize, before, newInfo, after];
  const out = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  let w = 0;
  for (const part of parts) {
    out.set(part, w);
    w += part.length;
  }
  return out;
}

/** The Duration stored in a WebM (seconds), or null: for tests and checks. */
export function webmDuration(webm: Uint8Array): number | null {
  const { info } = locate(webm);
  let scale = 1_000_000;
  let dur: number | null = null;
  for (const c of elements(webm, info.data, info.end)) {
    if (c.id === ID_TIMECODE_SCALE) scale = readUint(webm, c.data, c.end - c.data);
    if (c.id === ID_DURATION) {
      const v = new DataView(webm.buffer, webm.byteOffset + c.data, c.end - c.data);
      dur = c.end - c.data === 8 ? v.getFloat64(0) : v.getFloat32(0);
    }
  }
  return dur === null ? null : (dur * scale) / 1e9;
}
