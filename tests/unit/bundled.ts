import { readFileSync } from 'node:fs';

/** Paths of the bundled model named by public/models/manifest.json. */
export function bundledModel(): { onnx: string; json: string; name: string } {
  const manifest = JSON.parse(readFileSync('public/models/manifest.json', 'utf8')) as { default: string };
  return {
    name: manifest.default,
    onnx: `public/models/${manifest.default}.onnx`,
    json: `public/models/${manifest.default}.json`,
  };
}
