/**
 * Autosave: changes are batched for 300 ms and written to IndexedDB (the
 * parts that changed only). A failed save keeps the parts pending, says so
 * once, and retries with the next change.
 */
import { toSaved } from '../../src/inference/saved-features';
import { els } from './dom';
import { store } from './services';
import { state } from './state';
import { say } from './status';

export type Part = 'audio' | 'features' | 'motion' | 'avatars' | 'doc';

const pending = new Set<Part>();
let timer = 0;
let failed = false;
/** Reads the view (playhead, zoom, scroll) at save time; set by the timeline panel. */
let viewOf: () => { zoom: number; scroll: number } = () => ({ zoom: 1, scroll: 0 });

export function setViewSource(f: () => { zoom: number; scroll: number }): void {
  viewOf = f;
}

/** Once a kept, unreadable saved project is released, the next save writes every part (nothing of it may stay). */
let saveAll = false;
export function releaseKeptSave(): void {
  if (state.keptSaved === null) return;
  state.keptSaved = null;
  saveAll = true;
  els.saveState.textContent = '';
}

export function persist(...parts: Part[]): void {
  if (state.restoring || state.keptSaved !== null) return;
  if (saveAll) {
    parts = ['audio', 'motion', 'avatars', 'doc'];
    saveAll = false;
  }
  for (const p of parts) pending.add(p);
  clearTimeout(timer);
  timer = window.setTimeout(() => void flushSave(), 300);
}

export async function flushSave(): Promise<void> {
  const parts = [...pending];
  pending.clear();
  if (!parts.length) return;
  const { zoom, scroll } = viewOf();
  state.project.view = { ...state.project.view, time: els.player.currentTime || 0, zoom, scroll };
  try {
    // the recording's features go with its audio: a repeat visit restores them rather than extracting them again
    // (digested only when written: not on every edit of the marking)
    const withFeatures = parts.includes('audio') || parts.includes('features');
    const features =
      withFeatures && state.recording && state.audio ? toSaved(state.recording.features, state.audio.mono16k) : null;
    try {
      await store.save(state.project, parts, features);
    } catch (e) {
      if (!features) throw e;
      await store.save(state.project, parts, null); // the features are a speed-up: never what keeps the work unsaved
    }
    els.saveState.textContent = `saved ${new Date().toLocaleTimeString()}`;
    els.saveState.classList.remove('error');
    if (failed) say('Autosave works again: your work is saved in this browser.', 'info');
    failed = false;
  } catch (e) {
    for (const p of parts) pending.add(p); // retry with the next change
    els.saveState.textContent = 'not saved';
    els.saveState.classList.add('error');
    if (!failed) say((e as Error).message, 'error');
    failed = true;
  }
}

window.addEventListener('pagehide', () => void flushSave());
