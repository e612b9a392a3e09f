// `npm run evaluate`: rebuild the synthetic corpus when it is missing (byte-identical to the one the bundled
// model was trained on) and re-run the bundled model's evaluation, checking it against the numbers in its
// metadata. Writes docs/results/reproduced/ (the committed report in docs/results/ is left as it is).
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { ensureNode, ensurePython, root, run } from './setup.mjs';

ensureNode();
const py = ensurePython();
if (!existsSync(join(root, 'data', 'samples', 'stats.json'))) {
  console.log('› building the synthetic corpus (python -m s2m.data.synth, then s2m.data.build; about 2 minutes)…');
  run(py, ['-m', 's2m.data.synth']);
  run(py, ['-m', 's2m.data.build']);
}
const { default: model } = JSON.parse(readFileSync(join(root, 'public', 'models', 'manifest.json'), 'utf8'));
run(py, ['-m', 's2m.eval', '--model', `public/models/${model}.onnx`, '--check', '--out', 'docs/results/reproduced']);
