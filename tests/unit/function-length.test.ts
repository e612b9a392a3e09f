/**
 * No function of src/ or web/ is longer than 60 lines (small functions named after what they own), but for the two
 * numeric kernels, the FFT and YIN, which read best whole.
 */
import { readdirSync, readFileSync, statSync } from 'node:fs';
import { join } from 'node:path';
import ts from 'typescript';
import { describe, expect, it } from 'vitest';

const LIMIT = 60;
const KERNELS = new Set(['src/features/fft.ts forward', 'src/features/yin.ts f0']);

function files(dir: string): string[] {
  return readdirSync(dir).flatMap((n) => {
    const p = join(dir, n);
    return statSync(p).isDirectory() ? files(p) : p.endsWith('.ts') && !p.endsWith('.d.ts') ? [p] : [];
  });
}

/** "file name (lines)" of every function over the limit. */
function longFunctions(file: string): string[] {
  const sf = ts.createSourceFile(file, readFileSync(file, 'utf8'), ts.ScriptTarget.Latest, true);
  const out: string[] = [];
  const visit = (n: ts.Node) => {
    const fn =
      ts.isFunctionDeclaration(n) ||
      ts.isMethodDeclaration(n) ||
      ts.isArrowFunction(n) ||
      ts.isFunctionExpression(n) ||
      ts.isConstructorDeclaration(n);
    if (fn && n.body) {
      const lines =
        sf.getLineAndCharacterOfPosition(n.end).line - sf.getLineAndCharacterOfPosition(n.getStart()).line + 1;
      const name = `${file} ${(n as ts.FunctionDeclaration).name?.getText(sf) ?? '(anonymous)'}`;
      if (lines > LIMIT && !KERNELS.has(name)) out.push(`${name} (${lines} lines)`);
    }
    ts.forEachChild(n, visit);
  };
  visit(sf);
  return out;
}

describe('function length', () => {
  it(`no function in src/ or web/ is over ${LIMIT} lines, the FFT and YIN kernels aside`, () => {
    expect([...files('src'), ...files('web')].flatMap(longFunctions)).toEqual([]);
  });
});
