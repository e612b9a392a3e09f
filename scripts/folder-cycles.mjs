// Lint step: the folders of src/, and its files, import each other without cycles (a folder is one concern; a cycle
// between two folders or two files means one of them owns something of the other's; type-only imports count).
// Prints each cycle found and exits 1.
import { readdirSync, readFileSync, statSync } from 'node:fs';
import { dirname, join, relative, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const src = join(dirname(fileURLToPath(import.meta.url)), '..', 'src');
const folderOf = (file) => relative(src, file).split(sep)[0];

function files(dir) {
  return readdirSync(dir).flatMap((n) => {
    const p = join(dir, n);
    return statSync(p).isDirectory() ? files(p) : p.endsWith('.ts') ? [p] : [];
  });
}

/** folder → the other src/ folders its files import (type-only imports included: they are dependencies too). */
export function folderGraph() {
  const graph = new Map();
  for (const f of files(src)) {
    const from = folderOf(f);
    if (!f.slice(src.length + 1).includes(sep)) continue; // src/index.ts, the package entry, may import anything
    const deps = graph.get(from) ?? new Set();
    graph.set(from, deps);
    for (const m of readFileSync(f, 'utf8').matchAll(/(?:^|\n)\s*(?:import|export)[^'"]*?from\s+['"](\.[^'"]+)['"]/g)) {
      const target = resolve(dirname(f), m[1]);
      if (!target.startsWith(src + sep)) continue;
      const to = folderOf(target);
      if (to !== from && !to.endsWith('.ts')) deps.add(to);
    }
  }
  return graph;
}

/** file (relative to src/) → the src/ files it imports, type-only imports and re-exports included. */
export function fileGraph() {
  const all = new Set(files(src));
  const graph = new Map();
  for (const f of all) {
    const deps = new Set();
    for (const m of readFileSync(f, 'utf8').matchAll(/(?:^|\n)\s*(?:import|export)[^'"]*?from\s+['"](\.[^'"]+)['"]/g)) {
      const target = resolve(dirname(f), m[1]).replace(/\.js$/, '');
      const file = [target, `${target}.ts`, join(target, 'index.ts')].find((p) => all.has(p));
      if (file) deps.add(relative(src, file));
    }
    graph.set(relative(src, f), deps);
  }
  return graph;
}

export function cycles(graph) {
  const found = [];
  const state = new Map(); // 1 = on the path, 2 = done
  const path = [];
  const visit = (n) => {
    state.set(n, 1);
    path.push(n);
    for (const m of graph.get(n) ?? []) {
      if (state.get(m) === 1) found.push([...path.slice(path.indexOf(m)), m]);
      else if (!state.has(m)) visit(m);
    }
    path.pop();
    state.set(n, 2);
  };
  for (const n of [...graph.keys()].sort()) if (!state.has(n)) visit(n);
  return found;
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  const folders = cycles(folderGraph());
  const fileCycles = cycles(fileGraph());
  for (const c of folders) console.error(`src/ folder cycle: ${c.join(' → ')}`);
  for (const c of fileCycles) console.error(`src/ file cycle: ${c.join(' → ')}`);
  if (folders.length || fileCycles.length) {
    console.error('Move what one takes from the other into the one that owns it (or a lower one).');
    process.exit(1);
  }
  console.log('src/ folders and files: no import cycles');
}
