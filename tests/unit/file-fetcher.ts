import { readFile } from 'node:fs/promises';
import { resolve } from 'node:path';
import type { Fetcher } from '../../src/inference/handler';

/** The inference Worker's fetch, from the file system: a missing file answers 404 as a server would. */
export const fileFetcher: Fetcher = async (url) => {
  try {
    const buf = await readFile(resolve(url));
    return {
      ok: true,
      status: 200,
      arrayBuffer: async () => buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength) as ArrayBuffer,
      text: async () => buf.toString('utf8'),
    };
  } catch {
    return { ok: false, status: 404, arrayBuffer: async () => new ArrayBuffer(0), text: async () => '' };
  }
};
