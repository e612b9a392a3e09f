import { describe, expect, it } from 'vitest';

type Graph = Map<string, Set<string>>;
const lint = (await import(`${'../../scripts/folder-cycles.mjs'}`)) as {
  cycles(g: Graph): string[][];
  folderGraph(): Graph;
};

describe('the lint step that keeps src/ folders free of import cycles', () => {
  it('finds a cycle through three folders, and none in a chain', () => {
    const g: Graph = new Map([
      ['a', new Set(['b'])],
      ['b', new Set(['c'])],
      ['c', new Set(['a'])],
    ]);
    expect(lint.cycles(g)).toEqual([['a', 'b', 'c', 'a']]);
    g.set('c', new Set());
    expect(lint.cycles(g)).toEqual([]);
  });

  it('src/ has none, and its graph is read from the real imports', () => {
    const g = lint.folderGraph();
    expect(g.get('inference')?.has('contracts')).toBe(true);
    expect(lint.cycles(g)).toEqual([]);
  });
});
