// `npm run lint`: formatters and linters of both languages, read-only (CI runs it first).
// Biome for TypeScript/JavaScript/CSS/HTML/JSON, ruff for Python, no import cycles between src/ folders;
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
console.log('━━ src/ folder imports');
run(process.execPath, ['scripts/folder-cycles.mjs']);
console.log('lint clean');
