/**
 * Autosave in IndexedDB. The project is stored in parts (audio, motion, each
 * avatar, the document of marking + view) so that moving a segment writes a
 * few hundred bytes, not the recording again. Nothing is deleted except by
 * `clear()` (the page's explicit "New project"). A failed write (quota, private
 * mode) raises StoreError with what to do; the work in memory is untouched.
 */
import { PEOPLE } from '../contracts';
import {
  type AvatarChoice,
  emptyProject,
  type Project,
  readTake,
  readView,
  readVoices,
  type StoredFile,
} from './project';

const DB = 's2m-net-web';
const STORE = 'autosave';

export class StoreError extends Error {
  override name = 'StoreError';
}

function open(): Promise<IDBDatabase> {
  return new Promise((resolve, reject) => {
    const req = indexedDB.open(DB, 1);
    req.onupgradeneeded = () => req.result.createObjectStore(STORE);
    req.onsuccess = () => resolve(req.result);
    req.onerror = () => reject(req.error);
  });
}

function explain(e: unknown): StoreError {
  const err = e as DOMException;
  if (err?.name === 'QuotaExceededError')
    return new StoreError(
      "Autosave failed: the browser's storage for this site is full. Your work is still open here; save it with Export ▸ Project, or free space (site settings) and it will be saved again on the next change.",
    );
  return new StoreError(
    `Autosave failed (${err?.name ?? 'error'}: ${err?.message ?? e}). Your work is still open here; save it with Export ▸ Project.`,
  );
}

export class ProjectStore {
  private db: Promise<IDBDatabase> | null = null;

  private async tx<T>(
    mode: IDBTransactionMode,
    run: (s: IDBObjectStore) => IDBRequest<T> | undefined,
  ): Promise<T | undefined> {
    this.db ??= open();
    let db: IDBDatabase;
    try {
      db = await this.db;
    } catch (e) {
      this.db = null; // try to open again next time (storage may have been freed or re-enabled)
      throw explain(e);
    }
    return new Promise<T | undefined>((resolve, reject) => {
      let t: IDBTransaction;
      let req: IDBRequest<T> | undefined;
      try {
        t = db.transaction(STORE, mode);
        req = run(t.objectStore(STORE));
      } catch (e) {
        reject(explain(e));
        return;
      }
      t.oncomplete = () => resolve(req ? req.result : undefined);
      t.onerror = () => reject(explain(t.error));
      t.onabort = () => reject(explain(t.error));
    });
  }

  /**
   * Write the parts named (all when omitted). `features`: the recording's speech features, kept with its audio
   * (written with it, or alone as the part 'features'; src/inference/saved-features.ts checks them before they are
   * used again).
   */
  async save(
    p: Project,
    parts: Array<'audio' | 'features' | 'motion' | 'avatars' | 'doc'> = ['audio', 'motion', 'avatars', 'doc'],
    features: unknown = null,
  ): Promise<void> {
    await this.tx('readwrite', (s) => {
      if (parts.includes('audio') || parts.includes('features')) s.put(p.audio ? features : null, 'features');
      if (parts.includes('audio')) {
        s.put(p.audio, 'audio');
        s.put(p.voices, 'voices'); // derived from the per-person recordings that belong with it
      }
      if (parts.includes('motion')) s.put(p.motion, 'motion');
      if (parts.includes('avatars')) for (const [i, a] of p.avatars.entries()) s.put(a, `avatar${i}`);
      if (parts.includes('doc'))
        s.put({ segments: p.segments, view: p.view, savedAt: new Date().toISOString() }, 'doc');
      return undefined;
    });
  }

  /** The saved project, or null when nothing was ever saved (first visit). */
  async load(): Promise<Project | null> {
    return (await this.loadWithFeatures()).project;
  }

  /** The saved project and the features saved with its audio (unchecked: whatever the store holds, or null). */
  async loadWithFeatures(): Promise<{ project: Project | null; features: unknown }> {
    const all = new Map<string, unknown>();
    await this.tx('readonly', (s) => {
      const req = s.openCursor();
      req.onsuccess = () => {
        const c = req.result;
        if (!c) return;
        all.set(String(c.key), c.value);
        c.continue();
      };
      return undefined;
    });
    const doc = all.get('doc') as { segments: Project['segments']; view: Project['view'] } | undefined;
    if (!doc) return { project: null, features: null };
    const p = emptyProject();
    p.audio = (all.get('audio') as StoredFile | null) ?? null;
    const motion = (all.get('motion') as Project['motion']) ?? null;
    p.motion = motion && { ...motion, take: readTake(motion.take) };
    p.voices = readVoices(all.get('voices'));
    p.avatars = Array.from(
      { length: PEOPLE },
      (_, i) => (all.get(`avatar${i}`) as AvatarChoice) ?? { kind: 'procedural' },
    );
    p.segments = doc.segments ?? [];
    p.view = readView(doc.view);
    return { project: p, features: all.get('features') ?? null };
  }

  async clear(): Promise<void> {
    await this.tx('readwrite', (s) => s.clear());
  }
}
