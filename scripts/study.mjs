// `npm run study -- <build|render|serve|analyze> …`: python -m s2m.study with what it needs installed first — the
// Python environment, the built participant page (for serve and render), and the synthetic corpus (for a build from the
// corpus's held-out clips, made once: python -m s2m.data.synth && python -m s2m.data.build).
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { ensureNode, ensureOrtAssets, ensurePython, root, run } from './setup.mjs';

const args = process.argv.slice(2);
if (!['build', 'serve', 'analyze', 'render'].includes(args[0])) {
  console.log(
    'usage: npm run study -- build --preset paper --out studies/paper | render studies/paper | serve studies/paper | analyze studies/paper',
  );
  process.exit(2);
}
const py = ensurePython();
if (
  ['serve', 'render'].includes(args[0]) &&
  !args.includes('--dist') &&
  !existsSync(join(root, 'dist', 'study-render.html'))
) {
  ensureNode();
  ensureOrtAssets();
  run('npx', ['vite', 'build', '--logLevel', 'warn']);
}
const fromCorpus = args[0] === 'build' && !args.includes('--recording') && !args.includes('--data');
if (fromCorpus && !existsSync(join(root, 'data', 'samples', 'stats.json'))) {
  console.log('› building the synthetic corpus once (its held-out split gives the clips; a few minutes)…');
  run(py, ['-m', 's2m.data.synth']);
  run(py, ['-m', 's2m.data.build']);
}
if (args[0] === 'render') {
  const { renderStudy } = await import('./study-render.mjs');
  await renderStudy(py, args[1]);
} else run(py, ['-m', 's2m.study', ...args]);
