import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { describeModel, describeScores, plainModelLine } from '../../src/model/describe';
import { ModelMetaError, validateMeta } from '../../src/model/meta';
import { bundledModel } from './bundled';

describe('model description shown in the app', () => {
  const meta = validateMeta(JSON.parse(readFileSync(bundledModel().json, 'utf8')));

  it('says what trained the bundled model and how it scores on held-out data, with the ground truth beside it', () => {
    const text = describeModel(meta);
    expect(text).toContain('trained on');
    expect(text).toMatch(/synthetic/);
    expect(describeScores(meta)).toMatch(
      /held-out test: speakers' arms move [\d.]+× their listeners' \(ground truth [\d.]+×\); beat alignment [\d.]+ \(chance [\d.]+, ground truth [\d.]+\)/,
    );
  });

  it('says nothing about scores it does not have, and "untrained" plainly', () => {
    expect(describeScores({ ...meta, metrics: {} })).toBe('');
    expect(describeModel({ ...meta, metrics: {} })).not.toContain('held-out');
    expect(describeModel({ ...meta, trained: false })).toMatch(/untrained model \(random weights\)/);
  });
});

describe('plainModelLine: what trained the model and how it scores, without commands', () => {
  it('drops the parentheses (commands, tools) and keeps the data and the scores', () => {
    const meta = {
      trained: true,
      name: 'm',
      training: { data: "the project's synthetic corpus (python -m s2m.data.synth: eSpeak NG); 92 min in all" },
      metrics: {
        test: { energy_ratio: 3.49, beat_align: 0.28, beat_align_chance: 0.26 },
        groundTruth: { energy_ratio: 7.16, beat_align: 0.93 },
      },
    } as unknown as Parameters<typeof plainModelLine>[0];
    const line = plainModelLine(meta);
    expect(line).toBe(
      "The model was trained on the project's synthetic corpus; 92 min in all. On held-out conversations, speakers' arms move 3.5× their listeners' (ground truth 7.2×); beat alignment 0.28 (chance 0.26, ground truth 0.93).",
    );
    expect(line).not.toMatch(/python|s2m\./);
    expect(plainModelLine({ ...meta, trained: false })).toMatch(/^Untrained model/);
  });
});

describe('generator structures (shared vector tests/vectors/meta-structures.json, twin of export/s2m/shared/meta.py)', () => {
  const base = JSON.parse(readFileSync(bundledModel().json, 'utf8'));
  const { cases } = JSON.parse(readFileSync('tests/vectors/meta-structures.json', 'utf8')) as {
    cases: { sizes: Record<string, unknown>; error: string | null }[];
  };
  it.each(cases)('sizes $sizes → $error', ({ sizes, error }) => {
    const run = () => validateMeta({ ...base, sizes }, 'm.json');
    if (error === null) expect(run).not.toThrow();
    else expect(run).toThrow(new RegExp(`^m\\.json: .*${error.replace(/[.*+?^${}()|[\]\\]/g, '\\$&')}`));
  });
});

describe('validation problems (shared vector tests/vectors/meta-validation.json, twin of export/s2m/shared/meta.py)', () => {
  const base = JSON.parse(readFileSync(bundledModel().json, 'utf8'));
  const { cases } = JSON.parse(readFileSync('tests/vectors/meta-validation.json', 'utf8')) as {
    cases: { name: string; set: Record<string, unknown>; delete: string[]; code: string | null }[];
  };
  /** The bundled metadata with the case's fields set (dotted paths; integer segments index lists) and deleted. */
  const patched = (c: (typeof cases)[number]) => {
    const m = structuredClone(base);
    for (const [path, value] of Object.entries(c.set)) {
      const keys = path.split('.');
      const last = keys.pop() as string;
      const node = keys.reduce((n, k) => n[k], m);
      node[last] = value;
    }
    for (const k of c.delete) delete m[k];
    return m;
  };
  it.each(cases)('$name → $code', (c) => {
    let code: string | null = null;
    try {
      validateMeta(patched(c), 'm.json');
    } catch (e) {
      expect(e).toBeInstanceOf(ModelMetaError);
      code = (e as ModelMetaError).code;
    }
    expect(code).toBe(c.code);
  });
  it('covers every problem the validators name', () => {
    const named = new Set(cases.map((c) => c.code));
    for (const code of ['format', 'missing', 'variant', 'sha', 'bytes', 'arch', 'sizes', 'layout', 'std'])
      expect(named).toContain(code);
  });
});

describe('describeScores: the speaking arms against the ground truth', () => {
  it('states their median speed² ratio (geometric mean over interlocutors with numbers)', () => {
    const meta = {
      trained: true,
      metrics: {
        test: { energy_ratio: 9, arms_speed2_per: [4, 9, null] },
        groundTruth: { energy_ratio: 10, arms_speed2_per: [16, 9, 3] },
      },
    } as unknown as Parameters<typeof describeScores>[0];
    expect(describeScores(meta)).toContain("speaking arms move at 0.50× the ground truth's median speed²");
  });
});
