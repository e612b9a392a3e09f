// `npm run lint`: formatters and linters of both languages, read-only (CI runs it first).
// Biome for TypeScript/JavaScript/CSS/HTML/JSON, ruff for Python, the Python package's layer order (no import of
// a higher layer, no circle), the numbers of the README and docs/benchmarks.md against the files that measured them, no import cycles between
// src/ folders or files, docs/api.md's reference against the package .d.ts;
// `npm run format` applies the formatters' fixes.
import { ensureNode, ensurePython, run } from './setup.mjs';

const fix = process.argv.includes('--fix');
ensureNode();
const py = ensurePython();
const ruff = [py, '-m', 'ruff'];
console.log(`━━ Biome (${fix ? 'format and fix' : 'check'})`);
run('npx', fix ? ['biome', 'check', '--write', '.'] : ['biome', 'ci', '.']);
console.log(`━━ ruff (${fix ? 'format and fix' : 'check'})`);
run(ruff[0], [...ruff.slice(1), 'check', ...(fix ? ['--fix'] : []), '.']);
run(ruff[0], [...ruff.slice(1), 'format', ...(fix ? [] : ['--check']), '.']);
console.log('━━ Python layers (s2m.tools.layers)');
run(py, ['-m', 's2m.tools.layers'], { env: { ...process.env, PYTHONPATH: 'export' } });
console.log('━━ the numbers of README.md and docs/benchmarks.md (scripts/doc-numbers.mjs)');
run(process.execPath, ['scripts/doc-numbers.mjs']);
console.log('━━ src/ folder and file imports');
run(process.execPath, ['scripts/folder-cycles.mjs']);
console.log('━━ docs/api.md reference against the package .d.ts (scripts/api-docs.mjs)');
run(process.execPath, ['scripts/api-docs.mjs', '--check']);
console.log('lint clean');
