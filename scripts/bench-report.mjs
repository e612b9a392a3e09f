// What `npm run bench` writes besides its tables: docs/bench.json (the issue-13 schema) and docs/bench.svg
// (total time against audio length per model variant and the paper's totals, each with its least-squares line).
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';

/** Least-squares line y = a + b·x. */
export function linearFit(xs, ys) {
  const n = xs.length;
  const mx = xs.reduce((s, x) => s + x, 0) / n;
  const my = ys.reduce((s, y) => s + y, 0) / n;
  const sxx = xs.reduce((s, x) => s + (x - mx) ** 2, 0);
  const b = sxx > 0 ? xs.reduce((s, x, i) => s + (x - mx) * (ys[i] - my), 0) / sxx : 0;
  return { a: my - b * mx, b };
}

const COLORS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e'];

/** An SVG line plot of totalMs against audioSeconds, one series per model/variant, plus the paper's totals. */
export function benchSvg(rows, paper) {
  const W = 640;
  const H = 400;
  const m = { l: 60, r: 20, t: 30, b: 50 };
  const series = new Map();
  for (const r of rows) {
    const k = `${r.model} (${r.variant})`;
    if (!series.has(k)) series.set(k, []);
    series.get(k).push(r);
  }
  series.set(
    'paper, RTX 2080 Ti',
    Object.entries(paper).map(([s, t]) => ({ audioSeconds: Number(s), totalMs: t })),
  );
  const all = [...series.values()].flat();
  const xMax = Math.max(...all.map((r) => r.audioSeconds)) * 1.05;
  const yMax = Math.max(...all.map((r) => r.totalMs)) * 1.1;
  const X = (x) => m.l + (x / xMax) * (W - m.l - m.r);
  const Y = (y) => H - m.b - (y / yMax) * (H - m.t - m.b);
  const out = [
    `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" font-family="sans-serif" font-size="12">`,
    `<rect width="${W}" height="${H}" fill="white"/>`,
    `<text x="${W / 2}" y="18" text-anchor="middle">Whole pipeline time vs audio length (lines: least-squares fits)</text>`,
    `<line x1="${m.l}" y1="${H - m.b}" x2="${W - m.r}" y2="${H - m.b}" stroke="black"/>`,
    `<line x1="${m.l}" y1="${m.t}" x2="${m.l}" y2="${H - m.b}" stroke="black"/>`,
    `<text x="${W / 2}" y="${H - 12}" text-anchor="middle">audio (s)</text>`,
    `<text x="16" y="${H / 2}" text-anchor="middle" transform="rotate(-90 16 ${H / 2})">total (ms)</text>`,
  ];
  for (let i = 0; i <= 4; i++) {
    const yv = (yMax * i) / 4;
    out.push(`<text x="${m.l - 6}" y="${Y(yv) + 4}" text-anchor="end">${yv.toFixed(0)}</text>`);
    const xv = (xMax * i) / 4;
    out.push(`<text x="${X(xv)}" y="${H - m.b + 16}" text-anchor="middle">${xv.toFixed(0)}</text>`);
  }
  [...series.entries()].forEach(([name, pts], i) => {
    const c = COLORS[i % COLORS.length];
    const { a, b } = linearFit(
      pts.map((p) => p.audioSeconds),
      pts.map((p) => p.totalMs),
    );
    out.push(`<line x1="${X(0)}" y1="${Y(Math.max(0, a))}" x2="${X(xMax)}" y2="${Y(a + b * xMax)}" stroke="${c}"/>`);
    for (const p of pts) out.push(`<circle cx="${X(p.audioSeconds)}" cy="${Y(p.totalMs)}" r="4" fill="${c}"/>`);
    out.push(
      `<text x="${m.l + 10}" y="${m.t + 16 + 16 * i}" fill="${c}">${name}: ${b.toFixed(2)} ms per audio second ${a < 0 ? '−' : '+'} ${Math.abs(a).toFixed(0)} ms</text>`,
    );
  });
  out.push('</svg>');
  return out.join('\n');
}

export function writeBenchFiles(root, report, paper) {
  writeFileSync(join(root, 'docs', 'bench.json'), `${JSON.stringify(report, null, 1)}\n`);
  writeFileSync(join(root, 'docs', 'bench.svg'), benchSvg(report.rows, paper));
}
