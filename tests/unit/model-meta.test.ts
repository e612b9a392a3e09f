import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { describeModel, describeScores, validateMeta } from '../../src/model/meta';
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
