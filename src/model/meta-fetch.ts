/**
 * A model's metadata fetched and validated, with a message that says how to fix each way it can be wrong: the
 * inference Worker's load, and the element's live-model line (src/element/shared-clients.ts).
 */
import { type ModelMeta, validateMeta } from './meta';

export type MetaFetcher = (url: string) => Promise<{ ok: boolean; status: number; text(): Promise<string> }>;

/** Fetches the model's metadata and validates it, with a message that says how to fix each way it can be wrong. */
export async function fetchMeta(fetcher: MetaFetcher, metaUrl: string): Promise<ModelMeta> {
  const metaRes = await fetcher(metaUrl);
  if (!metaRes.ok)
    throw new Error(
      `The model metadata ${metaUrl} is missing (HTTP ${metaRes.status}). Every .onnx needs its .json beside it; re-export with \`python -m s2m.model.export\`.`,
    );
  let raw: unknown;
  const text = await metaRes.text();
  if (/^\s*</.test(text))
    throw new Error(
      `The model metadata ${metaUrl} is missing: the server answered with an HTML page (as servers that answer every path with their index page do). Check the model attribute or put <name>.json and <name>.onnx there.`,
    );
  try {
    raw = JSON.parse(text);
  } catch {
    throw new Error(`The model metadata ${metaUrl} is not valid JSON; re-export with \`python -m s2m.model.export\`.`);
  }
  return validateMeta(raw, metaUrl);
}
