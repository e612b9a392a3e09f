/**
 * What the page and the element say about a model, in words: what trained it and how it scores, from its metadata
 * (the validator and the types are in meta.ts).
 */
import type { ModelMeta } from './meta';

type TestRow = {
  energy_ratio?: number;
  beat_align?: number;
  beat_align_chance?: number;
  /** Speaking arms' median speed² per interlocutor (s2m.eval.arms); null where one speaks too little. */
  arms_speed2_per?: (number | null)[];
};

/** Geometric mean over interlocutors of model / ground truth (both finite and positive); null when none. */
function armSpeedRatio(t: TestRow, g: TestRow): number | null {
  const rs = (t.arms_speed2_per ?? [])
    .map((v, i) => [v, g.arms_speed2_per?.[i]] as const)
    .filter(([a, b]) => typeof a === 'number' && typeof b === 'number' && a > 0 && b > 0)
    .map(([a, b]) => Math.log((a as number) / (b as number)));
  return rs.length ? Math.exp(rs.reduce((x, y) => x + y, 0) / rs.length) : null;
}

/** How the model scores on its held-out test split (s2m.eval, stored by s2m.model.export), in words; '' if unknown. */
export function describeScores(meta: ModelMeta): string {
  const offline = offlineScores(meta);
  const live = liveScores(meta);
  return offline && live ? `${offline}; ${live}` : offline || live;
}

type EdgeGaze = { gaze?: { p50?: number; p95?: number } };

/** s2m.tools.live_edge's gaze timing stored in the metadata (a live generator's), in words; '' without it. */
function liveScores(meta: ModelMeta): string {
  const e = (meta.metrics as { liveEdge?: { live?: EdgeGaze; truth?: EdgeGaze } } | undefined)?.liveEdge;
  const [l, g] = [e?.live?.gaze, e?.truth?.gaze];
  if (
    typeof l?.p50 !== 'number' ||
    typeof l.p95 !== 'number' ||
    typeof g?.p50 !== 'number' ||
    typeof g.p95 !== 'number'
  )
    return '';
  const ms = (x: number) => `${Math.round(x)}`;
  return `live, held-out turns: both listeners look at a new speaker ${ms(l.p50)} / ${ms(l.p95)} ms (median / 95th percentile) into the turn (ground truth ${ms(g.p50)} / ${ms(g.p95)} ms)`;
}

function offlineScores(meta: ModelMeta): string {
  const m = meta.metrics as { test?: TestRow; groundTruth?: TestRow };
  const t = m?.test;
  const g = m?.groundTruth;
  if (!t || typeof t.energy_ratio !== 'number' || !g || typeof g.energy_ratio !== 'number') return '';
  let s = `held-out test: speakers' arms move ${t.energy_ratio.toFixed(1)}× their listeners' (ground truth ${g.energy_ratio.toFixed(1)}×)`;
  if (typeof t.beat_align === 'number' && typeof t.beat_align_chance === 'number' && typeof g.beat_align === 'number') {
    s += `; beat alignment ${t.beat_align.toFixed(2)} (chance ${t.beat_align_chance.toFixed(2)}, ground truth ${g.beat_align.toFixed(2)})`;
  }
  const speed = armSpeedRatio(t, g);
  if (speed !== null) s += `; speaking arms move at ${speed.toFixed(2)}× the ground truth's median speed²`;
  return s;
}

/**
 * The line the page shows without opening anything: what trained the model and how it scores, in plain words
 * (the metadata's parentheses, which name commands and tools, are left to "About the model").
 */
export function plainModelLine(meta: ModelMeta): string {
  if (!meta.trained) return 'Untrained model (random weights): the motion is not learned from data.';
  const data = (meta.training.data ?? 'unknown data').replace(/\s*\([^)]*\)/g, '');
  const scores = describeScores(meta);
  return `The model was trained on ${data}${scores ? `. On ${scores.replace(/^held-out test: /, 'held-out conversations, ')}` : ''}.`;
}

/** What to show the user about the model: name, what trained it and how it scores; "untrained" plainly when it is. */
export function describeModel(meta: ModelMeta): string {
  if (!meta.trained)
    return `${meta.name} (${meta.variant}) — untrained model (random weights): the motion is not learned from data`;
  const scores = describeScores(meta);
  return `${meta.name} (${meta.variant}) — trained on ${meta.training.data ?? 'unknown data'}${scores ? `; ${scores}` : ''}`;
}
