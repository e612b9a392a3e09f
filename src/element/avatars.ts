/** The element's `avatars` attribute: up to three VRM URLs, one per seat ("-" keeps that seat's built-in avatar). */
import type { StageAvatar } from '../avatar/avatar';
import { loadVrmAvatar } from '../avatar/vrm';
import type { Stage } from '../stage/stage';

export function parseAvatars(attr: string | null): (string | null)[] {
  const urls = (attr ?? '')
    .trim()
    .split(/[\s,]+/)
    .filter(Boolean);
  if (urls.length > 3)
    throw new Error(
      `The avatars attribute names ${urls.length} files; give at most three (one per seat, "-" to skip).`,
    );
  return [0, 1, 2].map((i) => (urls[i] && urls[i] !== '-' ? urls[i] : null));
}

/** Fetch and load one seat's VRM; the message of a failure names the seat, the URL and the fix. */
export async function fetchAvatar(url: string, seat: number, base: string): Promise<StageAvatar> {
  const r = await fetch(new URL(url, base)).catch((e: Error) => {
    throw new Error(`The avatar for seat ${seat + 1} (${url}) could not be fetched: ${e.message}.`);
  });
  if (!r.ok)
    throw new Error(
      `The avatar for seat ${seat + 1} (${url}) could not be loaded (HTTP ${r.status}); that seat keeps its built-in avatar.`,
    );
  return loadVrmAvatar(await r.arrayBuffer(), url.split('/').pop() ?? url);
}

/**
 * Put each seat's VRM on the stage; a seat that fails keeps its avatar and reports through `fail`. Resolves with
 * which seats got theirs, or null when the attribute itself is wrong (reported too).
 */
export async function loadSeatAvatars(
  attr: string | null,
  stage: () => Stage | null,
  fail: (e: unknown) => void,
): Promise<boolean[] | null> {
  let urls: (string | null)[];
  try {
    urls = parseAvatars(attr);
  } catch (e) {
    fail(e);
    return null;
  }
  return Promise.all(
    urls.map(async (url, seat) => {
      if (!url) return false;
      try {
        const avatar = await fetchAvatar(url, seat, document.baseURI);
        const s = stage();
        if (s) s.setAvatar(seat, avatar);
        else avatar.dispose(); // the element left the page meanwhile
        return !!s;
      } catch (e) {
        fail(e);
        return false;
      }
    }),
  );
}
