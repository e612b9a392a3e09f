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

/** Returns a copy of the WebM with its duration set (seconds). */
export function setWebmDuration(webm: Uint8Array, seconds: number): Uint8Array {
  let p = 0;
  const hdr = readId(webm, p);
  if (hdr.id !== 0x1a45dfa3) throw new WebmError('not a WebM/Matroska file (no EBML header)');
  const hs = readSize(webm, p + hdr.length);
  p += hdr.length + hs.length + hs.value;
  const seg = readId(webm, p);
  if (seg.id !== ID_SEGMENT) throw new WebmError('no Segment after the EBML header');
  const segSizeAt = p + seg.length;
  const segSize = readSize(webm, segSizeAt);
  const segData = segSizeAt + segSize.length;
  let q = segData;
  while (q < webm.length) {
    const el = readId(webm, q);
    const sz = readSize(webm, q + el.length);
    const data = q + el.length + sz.length;
    if (el.id === ID_INFO) {
      let scale = 1_000_000;
      let r = data;
      const end = data + sz.value;
      const kept: Uint8Array[] = [];
      while (r < end) {
        const c = readId(webm, r);
        const cs = readSize(webm, r + c.length);
        const next = r + c.length + cs.length + cs.value;
        if (c.id === ID_TIMECODE_SCALE) scale = readUint(webm, r + c.length + cs.length, cs.value);
        if (c.id !== ID_DURATION) kept.push(webm.subarray(r, next));
        r = next;
      }
      const dur = new Uint8Array(11);
      dur.set([0x44, 0x89, 0x88]);
      new DataView(dur.buffer).setFloat64(3, (seconds * 1e9) / scale);
      const body = kept.reduce((n, k) => n + k.length, 0) + dur.length;
      const info = new Uint8Array(4 + 8 + body);
      info.set([0x15, 0x49, 0xa9, 0x66]);
      info.set(size8(body), 4);
      let o = 12;
      for (const k of kept) {
        info.set(k, o);
        o += k.length;
      }
      info.set(dur, o);
      const before = webm.subarray(segData, q);
      const after = webm.subarray(data + sz.value);
      const segBody = before.length + info.length + after.length;
      const head = webm.subarray(0, segSizeAt);
      const segSizeBytes = segSize.unknown ? webm.subarray(segSizeAt, segData) : size8(segBody);
      const out = new Uint8Array(head.length + segSizeBytes.length + segBody);
      let w = 0;
      for (const part of [head, segSizeBytes, before, info, after]) {
        out.set(part, w);
        w += part.length;
      }
      return out;
    }
    if (sz.unknown) break;
    q = data + sz.value;
  }
  throw new WebmError('no Segment Info element found');
}

/** The Duration stored in a WebM (seconds), or null: for tests and checks. */
export function webmDuration(webm: Uint8Array): number | null {
  const i = findInfo(webm);
  if (!i) return null;
  let scale = 1_000_000;
  let dur: number | null = null;
  for (let r = i.data; r < i.end; ) {
    const c = readId(webm, r);
    const cs = readSize(webm, r + c.length);
    const at = r + c.length + cs.length;
    if (c.id === ID_TIMECODE_SCALE) scale = readUint(webm, at, cs.value);
    if (c.id === ID_DURATION) dur = cs.value === 8 ? new DataView(webm.buffer, webm.byteOffset + at, 8).getFloat64(0) : new DataView(webm.buffer, webm.byteOffset + at, 4).getFloat32(0);
    r = at + cs.value;
  }
  return dur === null ? null : (dur * scale) / 1e9;
}

function findInfo(webm: Uint8Array): { data: number; end: number } | null {
  const hdr = readId(webm, 0);
  const hs = readSize(webm, hdr.length);
  let p = hdr.length + hs.length + hs.value;
  const seg = readId(webm, p);
  if (seg.id !== ID_SEGMENT) return null;
  const ss = readSize(webm, p + seg.length);
  p += seg.length + ss.length;
  while (p < webm.length) {
    const el = readId(webm, p);
    const sz = readSize(webm, p + el.length);
    const data = p + el.length + sz.length;
    if (el.id === ID_INFO) return { data, end: data + sz.value };
    if (sz.unknown) return null;
    p = data + sz.value;
  }
  return null;
}
