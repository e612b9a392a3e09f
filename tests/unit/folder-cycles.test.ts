import { describe, expect, it } from 'vitest';

type Graph = Map<string, Set<string>>;
const lint = (await import(`${'../../scripts/folder-cycles.mjs'}`)) as {
  cycles(g: Graph): string[][];
  folderGraph(): Graph;
  fileGraph(): Graph;
};

describe('the lint step that keeps src/ folders and files free of import cycles', () => {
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

  it('src/ files have none either, type-only imports counted', () => {
    const g = lint.fileGraph();
    expect(g.get('motion/life.ts')?.has('motion/clip.ts')).toBe(true); // `import type` is read
    expect(g.get('element/conversation.ts')?.has('element/events.ts')).toBe(true);
    expect(lint.cycles(g)).toEqual([]);
    g.get('motion/clip.ts')?.add('motion/life.ts'); // the type-only circle these two had
    expect(lint.cycles(g)).toEqual([['motion/life.ts', 'motion/clip.ts', 'motion/life.ts']]);
  });
});
