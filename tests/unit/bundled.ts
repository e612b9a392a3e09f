import { readFileSync } from 'node:fs';

/** Paths of a bundled model named by public/models/manifest.json: the app's default, live mode's or the lite one. */
export function bundledModel(role: 'default' | 'live' | 'lite' = 'default'): {
  onnx: string;
  json: string;
  name: string;
} {
  const manifest = JSON.parse(readFileSync('public/models/manifest.json', 'utf8')) as Record<string, string>;
  const name = manifest[role];
  return { name, onnx: `public/models/${name}.onnx`, json: `public/models/${name}.json` };
}
