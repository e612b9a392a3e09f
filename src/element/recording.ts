/** The element's src and labels attributes: fetched, decoded and parsed, each failure named with its URL. */
import { type DecodedAudio, decodeAudio } from '../audio/decode';
import { PEOPLE } from '../contracts';
import { checkPeople, type Segment } from '../motion/marking';
import { parseLabels } from '../timeline/labels';

export async function fetchRecording(
  src: string,
  labels: string | null,
): Promise<{ bytes: ArrayBuffer; decoded: DecodedAudio; segments: Segment[] | null }> {
  const r = await fetch(new URL(src, document.baseURI));
  if (!r.ok) throw new Error(`The recording ${src} could not be loaded (HTTP ${r.status}).`);
  const bytes = await r.arrayBuffer();
  const decoded = await decodeAudio(bytes, src.split('/').pop() ?? src);
  if (!labels) return { bytes, decoded, segments: null };
  const l = await fetch(new URL(labels, document.baseURI));
  if (!l.ok) throw new Error(`The labels ${labels} could not be loaded (HTTP ${l.status}).`);
  const segments = parseLabels(await l.text(), labels, decoded.duration);
  checkPeople(segments, PEOPLE, 'this element'); // its stage and its model are three people's
  return { bytes, decoded, segments };
}
