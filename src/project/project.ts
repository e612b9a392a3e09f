/**
 * A project: the audio file as loaded, the speaker marking, the generated
 * motion, the avatar chosen for each seat and the view. One format serves the
 * autosave (src/project/store.ts) and the project file the user downloads
 * (*.s2m): the magic "S2MPROJ1", a little-endian uint32 JSON length, the JSON
 * (binary parts replaced by {offset, length} into what follows), the bytes.
 */
import { MOTION_DIM, PEOPLE } from '../contracts';
import { ALL_ON, type LifeToggles, type Voices } from '../motion/life';
import type { Segment } from '../motion/marking';

export interface StoredFile {
  name: string;
  type: string;
  bytes: ArrayBuffer;
}

export type AvatarChoice = { kind: 'procedural' } | { kind: 'vrm'; file: StoredFile };

export interface ProjectView {
  camera: string;
  time: number;
  speed: number;
  loop: [number, number] | null;
  zoom: number; // seconds visible in the timeline (0 = whole recording)
  scroll: number; // seconds at the left edge
  gaze: boolean; // gaze arrows shown
  /** Face and idle life shown: mouths, blinks (with gaze micro-saccades), breathing. */
  life: LifeToggles;
  /** The camera as the user left it (after orbiting), or null for the preset's. */
  orbit?: { position: [number, number, number]; target: [number, number, number] } | null;
}

export interface Project {
  audio: StoredFile | null;
  segments: Segment[];
  /**
   * The generated motion and the marking it was generated from; `take`: which sample of a model with a noise input
   * (0 when absent).
   */
  motion: {
    frames: number;
    data: Float32Array;
    model: string;
    trained: boolean;
    segments?: Segment[];
    take?: number;
  } | null;
  avatars: AvatarChoice[];
  view: ProjectView;
  /** Each person's voice from their own recording (per-person import): their mouth follows it, not the mix. */
  voices: Voices | null;
}

export const DEFAULT_VIEW: ProjectView = {
  camera: 'overview',
  time: 0,
  speed: 1,
  loop: null,
  zoom: 0,
  scroll: 0,
  gaze: false,
  life: { ...ALL_ON },
  orbit: null,
};

export function emptyProject(): Project {
  return {
    audio: null,
    segments: [],
    motion: null,
    avatars: Array.from({ length: PEOPLE }, () => ({ kind: 'procedural' as const })),
    view: { ...DEFAULT_VIEW },
    voices: null,
  };
}

/** `v` when its arrays fit its frame count (a damaged saved value is dropped: mouths then follow the mix). */
export function readVoices(v: unknown): Voices | null {
  const o = v as Partial<Voices> | null;
  const n = o?.frames;
  if (!o || !Number.isInteger(n) || (n as number) < 0) return null;
  const fits = (a: unknown) => a instanceof Float32Array && a.length === (n as number) * PEOPLE;
  return fits(o.levels) && fits(o.tilts) && fits(o.voiced) ? (o as Voices) : null;
}

const finite = (v: unknown): v is number => typeof v === 'number' && Number.isFinite(v);
const vec3 = (v: unknown): v is [number, number, number] => Array.isArray(v) && v.length === 3 && v.every(finite);

/**
 * The saved view, field by field: a field that is missing or not what it should be takes its default (the view is
 * a convenience; a damaged one must not stop the recording, marking and motion from opening).
 */
export function readView(v: Partial<ProjectView> | undefined): ProjectView {
  const o = (v ?? {}) as Record<string, unknown>;
  const loop = o.loop as unknown[] | null | undefined;
  const orbit = o.orbit as { position?: unknown; target?: unknown } | null | undefined;
  return {
    camera: typeof o.camera === 'string' ? o.camera : DEFAULT_VIEW.camera,
    time: finite(o.time) && o.time >= 0 ? o.time : DEFAULT_VIEW.time,
    speed: finite(o.speed) && o.speed > 0 && o.speed <= 4 ? o.speed : DEFAULT_VIEW.speed,
    loop:
      Array.isArray(loop) && loop.length === 2 && finite(loop[0]) && finite(loop[1]) && loop[0] < loop[1]
        ? [loop[0], loop[1]]
        : null,
    zoom: finite(o.zoom) && o.zoom >= 0 ? o.zoom : DEFAULT_VIEW.zoom,
    scroll: finite(o.scroll) && o.scroll >= 0 ? o.scroll : DEFAULT_VIEW.scroll,
    gaze: o.gaze === true,
    life: readLife(o.life),
    orbit:
      orbit && vec3(orbit.position) && vec3(orbit.target) ? { position: orbit.position, target: orbit.target } : null,
  };
}

function readLife(v: unknown): LifeToggles {
  const o = (v && typeof v === 'object' ? v : {}) as Record<string, unknown>;
  return { mouths: o.mouths !== false, blinks: o.blinks !== false, breathing: o.breathing !== false };
}

export class ProjectError extends Error {
  override name = 'ProjectError';
}

const MAGIC = 'S2MPROJ1';

/** A project file's JSON header as written by encodeProject; read field by field, nothing trusted. */
interface Header {
  format?: unknown;
  audio?: StoredRef | null;
  motion?: { frames: number; data: Ref; model: unknown; trained: unknown; segments?: unknown; take?: unknown } | null;
  segments?: unknown;
  avatars?: ({ kind?: string; file: StoredRef } | undefined)[];
  view?: Partial<Project['view']>;
  voices?: { frames: number; levels: Ref; tilts: Ref; voiced: Ref } | null;
}
interface StoredRef {
  name: string;
  type: string;
  bytes: Ref;
}

interface Ref {
  offset: number;
  length: number;
}

export function encodeProject(p: Project): Blob {
  const parts: ArrayBuffer[] = [];
  let offset = 0;
  const ref = (b: ArrayBuffer): Ref => {
    parts.push(b);
    const r = { offset, length: b.byteLength };
    offset += b.byteLength;
    return r;
  };
  const file = (f: StoredFile) => ({ name: f.name, type: f.type, bytes: ref(f.bytes) });
  const json = {
    format: 's2m-project/1',
    audio: p.audio ? file(p.audio) : null,
    segments: p.segments,
    motion: p.motion
      ? {
          frames: p.motion.frames,
          model: p.motion.model,
          trained: p.motion.trained,
          segments: p.motion.segments,
          take: p.motion.take ?? 0,
          data: ref(p.motion.data.slice().buffer),
        }
      : null,
    avatars: p.avatars.map((a) => (a.kind === 'vrm' ? { kind: 'vrm', file: file(a.file) } : { kind: 'procedural' })),
    view: p.view,
    voices: p.voices
      ? {
          frames: p.voices.frames,
          levels: ref(p.voices.levels.slice().buffer),
          tilts: ref(p.voices.tilts.slice().buffer),
          voiced: ref(p.voices.voiced.slice().buffer),
        }
      : null,
  };
  const text = new TextEncoder().encode(JSON.stringify(json));
  const head = new Uint8Array(12);
  head.set(new TextEncoder().encode(MAGIC));
  new DataView(head.buffer).setUint32(8, text.length, true);
  return new Blob([head, text, ...parts], { type: 'application/x-s2m-project' });
}

type Bad = (why: string) => ProjectError;

/** The error for a file that is not a usable project, saying why. */
function badProject(fileName: string): Bad {
  return (why) =>
    new ProjectError(
      `${fileName} is not a usable S2M-Net project (${why}). Open a .s2m file saved by "Export ▸ Project"; your current work is unchanged.`,
    );
}

/** The JSON header and the offset of the bytes after it; refuses a file without the magic or with a damaged header. */
function readHeader(buf: ArrayBuffer, bad: Bad): { j: Header; base: number } {
  if (buf.byteLength < 12 || new TextDecoder().decode(new Uint8Array(buf, 0, 8)) !== MAGIC)
    throw bad('it does not start with S2MPROJ1');
  const n = new DataView(buf).getUint32(8, true);
  if (12 + n > buf.byteLength) throw bad('it is truncated');
  let j: Header;
  try {
    j = JSON.parse(new TextDecoder().decode(new Uint8Array(buf, 12, n)));
  } catch {
    throw bad('its header is not JSON');
  }
  if (j?.format !== 's2m-project/1') throw bad(`unknown format ${JSON.stringify(j?.format)}`);
  return { j, base: 12 + n };
}

/** Reads the binary parts the header refers to (from `base` on), refusing one that runs past the end. */
function payloadReader(buf: ArrayBuffer, base: number, bad: Bad) {
  const bytes = (r: Ref): ArrayBuffer => {
    if (!r || !Number.isInteger(r.offset) || !Number.isInteger(r.length) || base + r.offset + r.length > buf.byteLength)
      throw bad('it is truncated');
    return buf.slice(base + r.offset, base + r.offset + r.length);
  };
  const floats = (r: Ref): Float32Array => {
    const b = bytes(r);
    if (b.byteLength % 4) throw bad('a float array in it has a partial value');
    return new Float32Array(b);
  };
  const file = (f: StoredRef): StoredFile => ({
    name: String(f.name),
    type: String(f.type ?? ''),
    bytes: bytes(f.bytes),
  });
  return { floats, file };
}

type Payload = ReturnType<typeof payloadReader>;

/** The saved motion, its data checked against its frame count. */
function readMotion(m: NonNullable<Header['motion']>, p: Payload, bad: Bad): NonNullable<Project['motion']> {
  const data = p.floats(m.data);
  if (data.length !== m.frames * MOTION_DIM) throw bad('its motion has the wrong size');
  return {
    frames: m.frames,
    data,
    model: String(m.model),
    trained: !!m.trained,
    segments: Array.isArray(m.segments) ? (m.segments as Segment[]) : undefined,
    take: readTake(m.take),
  };
}

/** A saved take: an integer from 0 to 2³² − 1, else 0 (the first take). */
export function readTake(t: unknown): number {
  return typeof t === 'number' && Number.isInteger(t) && t >= 0 && t <= 0xffffffff ? t : 0;
}

/** Each seat's avatar: a saved VRM file, otherwise the built-in one. */
function readAvatars(avatars: Header['avatars'], p: Payload): AvatarChoice[] {
  return Array.from({ length: PEOPLE }, (_, i) => {
    const a = avatars?.[i];
    return a?.kind === 'vrm' ? { kind: 'vrm', file: p.file(a.file) } : { kind: 'procedural' };
  });
}

/** Reads a project file written by encodeProject; a ProjectError says why a file cannot be opened. */
export function decodeProject(buf: ArrayBuffer, fileName = 'the project file'): Project {
  const bad = badProject(fileName);
  const { j, base } = readHeader(buf, bad);
  const p = payloadReader(buf, base, bad);
  const motion = j.motion ? readMotion(j.motion, p, bad) : null;
  const segs = j.segments;
  if (!Array.isArray(segs)) throw bad('it has no marking');
  const avatars = readAvatars(j.avatars, p);
  return {
    audio: j.audio ? p.file(j.audio) : null,
    segments: (segs as Segment[]).map((s) => ({ start: Number(s.start), end: Number(s.end), who: Number(s.who) })),
    motion,
    avatars,
    view: readView(j.view),
    voices: j.voices
      ? readVoices({
          frames: j.voices.frames,
          levels: p.floats(j.voices.levels),
          tilts: p.floats(j.voices.tilts),
          voiced: p.floats(j.voices.voiced),
        })
      : null,
  };
}
