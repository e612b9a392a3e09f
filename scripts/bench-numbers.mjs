// docs/benchmarks.md's numbers, rendered from the benchmarks' JSON (scripts/doc-numbers.mjs puts them between the
// document's `<!-- numbers:NAME -->` markers and checks them in `npm run lint`). Each goal's verdict is computed
// here from the same numbers, so a document cannot call a goal met that the measurement missed.
const f = (x, d) => (x === null || x === undefined ? '—' : x.toFixed(d));
const ms = (x) => Math.round(x).toLocaleString('en-US');
const verdict = (ok) => (ok ? 'met' : '**not met**');

/** The pipeline run of `npm run bench`: one row per model, variant and length. */
function pipelineBlock(b) {
  const head =
    '| model | variant | audio (s) | decode | features | inference | post | total | paper total | ×paper | first playable | native inference | WASM ÷ native |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|';
  const rows = b.rows.map(
    (r) =>
      `| ${r.model} | ${r.variant} | ${r.audioSeconds} | ${ms(r.decodeMs)} | ${ms(r.featuresMs)} | ${ms(r.inferenceMs)} | ${ms(r.postMs)} | ${ms(r.totalMs)} | ${ms(r.paperTotalMs)} | ${f(r.totalMs / r.paperTotalMs, 2)} | ${ms(r.firstPlayableMs)} | ${ms(r.nativeInferenceMs)} | ${f(r.inferenceMs / r.nativeInferenceMs, 1)} |`,
  );
  const o = b.overlap214;
  const l = b.long;
  return [
    `Measured on ${b.machine}; milliseconds, one run.`,
    '',
    head,
    ...rows,
    '',
    `The Python reference (\`python -m s2m.shared.generate\`, native onnxruntime, a whole process) takes ${ms(b.pythonGenerateMs214)} ms for 214.2 s.`,
    `Features and inference of one 214.2 s recording at once (\`overlap214\`): ${ms(o.togetherMs)} ms, against ${ms(o.oneAfterTheOtherMs)} ms one after the other and ${ms(o.slowerAloneMs)} ms for the slower stage alone.`,
    `A ${l.minutes}-minute recording: ${ms(l.totalMs)} ms in all; peak memory ${ms(l.peakMiB)} MiB (${l.measure}) against ${ms(l.idleMiB)} MiB before the page opened and ${ms(l.appIdleMiB)} MiB with the page open and its model loaded.`,
  ].join('\n');
}

/** Each speed and memory goal against the measurement. */
function goalsBlock(b) {
  const ship = b.rows.filter((r) => r.model === b.rows[0].model && r.variant === 'float32');
  const at214 = ship.find((r) => r.audioSeconds > 200);
  const wasm = ship.map((r) => r.inferenceMs / r.nativeInferenceMs);
  const first = ship.map((r) => r.firstPlayableMs);
  const o = b.overlap214;
  const l = b.long;
  const perAudio = (l.totalMs / (l.minutes * 60)) * 214.2;
  const rows = [
    ['whole pipeline, 214.2 s of audio', '≤ the paper (355 ms)', `${ms(at214.totalMs)} ms`, at214.totalMs <= 355],
    [
      'features and inference at once',
      '≤ 1.2× the slower stage alone',
      `${f(o.togetherMs / o.slowerAloneMs, 2)}×`,
      o.togetherMs <= 1.2 * o.slowerAloneMs,
    ],
    [
      'WASM inference ÷ native, same threads',
      '≤ 1.5×',
      `${f(Math.min(...wasm), 1)}–${f(Math.max(...wasm), 1)}×`,
      Math.max(...wasm) <= 1.5,
    ],
    [
      'first motion playable',
      '≤ 100 ms',
      `${ms(Math.min(...first))}–${ms(Math.max(...first))} ms`,
      Math.max(...first) <= 100,
    ],
    [
      `${l.minutes} minutes: time per 214.2 s of audio`,
      '≤ the 214.2 s row',
      `${ms(perAudio)} ms`,
      perAudio <= at214.totalMs,
    ],
    [
      `${l.minutes} minutes: peak memory`,
      '≤ before the page + 1 GiB',
      `+${ms(l.peakMiB - l.idleMiB)} MiB`,
      l.peakMiB - l.idleMiB <= 1024,
    ],
    ['first visit → the sample playable', '≤ 3,000 ms', `${ms(b.firstVisitMs)} ms`, b.firstVisitMs <= 3000],
    ['repeat visit → the work playable', '≤ 1,000 ms', `${ms(b.repeatVisitMs)} ms`, b.repeatVisitMs <= 1000],
  ];
  return [
    '| goal | target | measured | |',
    '|---|---|---|---|',
    ...rows.map(([g, t, m, ok]) => `| ${g} | ${t} | ${m} | ${verdict(ok)} |`),
  ].join('\n');
}

/** `npm run bench:visit`: each step's median time from navigation. */
function visitBlock(b) {
  const steps = [...new Set([...Object.keys(b.firstVisitSteps), ...Object.keys(b.repeatVisitSteps)])];
  const cell = (x) => (x === undefined ? '–' : ms(x));
  return [
    `Measured on ${b.visitMachine}; medians of three rounds, each in a new browser context.`,
    '',
    '| step (ms from navigation) | first visit | repeat visit |',
    '|---|---|---|',
    ...steps.map((s) => `| ${s} | ${cell(b.firstVisitSteps[s])} | ${cell(b.repeatVisitSteps[s])} |`),
    `| **playable** | **${ms(b.firstVisitMs)}** | **${ms(b.repeatVisitMs)}** |`,
    `| all the motion generated | ${ms(b.firstVisitGeneratedMs)} | ${ms(b.repeatVisitGeneratedMs)} |`,
  ].join('\n');
}

/** `npm run bench:stage`: frames per second with the faces shown and hidden. */
function stageBlock(s) {
  const r = s.framesPerSecond.runs;
  const range = (xs) => `${f(Math.min(...xs), 1)}–${f(Math.max(...xs), 1)}`;
  return [
    `Measured on ${s.machine}, ${s.viewport}, renderer ${s.renderer}:`,
    '',
    '| | frames/s (median of 3 runs) | runs |',
    '|---|---|---|',
    `| faces shown | ${f(s.framesPerSecond.facesShown, 1)} | ${range(r.shown)} |`,
    `| faces hidden | ${f(s.framesPerSecond.facesHidden, 1)} | ${range(r.hidden)} |`,
    `| shown ÷ hidden | ${f(s.ratio, 2)} | |`,
  ].join('\n');
}

/** `npm run bench:live`: latency from each turn's audible onset, per condition. */
function liveBlock(l) {
  const pp = (x) => `${ms(x.p50)} / ${ms(x.p95)}`;
  const head =
    '| run | onsets | mouth open | speaker shown speaking | frames arrived | both listeners look | arms after ÷ before (p50) | generator + VAD, share of a core | animation frames/s |\n|---|---|---|---|---|---|---|---|---|';
  const rows = l.runs.map(
    (r) =>
      `| ${r.label} | ${r.onsets} | ${pp(r.mouth)} | ${pp(r.speaker)} | ${pp(r.arrival)} | ${pp(r.gaze)} | ${f(r.armRatio.p50, 1)} | ${Math.round(100 * r.stats.cpuShare)} % | ${f(r.animationFps, 1)} |`,
  );
  const g = l.offline.gazeMs;
  return [
    `Measured on ${l.machine}; p50 / p95 in ms from each turn's audible onset in the received stream.`,
    '',
    head,
    ...rows,
    '',
    `The offline pipeline on the same turns (\`s2m.shared.generate\`, exact labels): both listeners look at the speaker ${ms(Math.min(...g))}–${ms(Math.max(...g))} ms into the turn.`,
  ].join('\n');
}

/** Every block of docs/benchmarks.md, given a reader of the repository's JSON files. */
export function benchBlocks(read) {
  const bench = read('docs/bench.json');
  return {
    pipeline: pipelineBlock(bench),
    goals: goalsBlock(bench),
    visit: visitBlock(bench),
    stage: stageBlock(read('docs/bench-stage.json')),
    live: liveBlock(read('docs/bench-live.json')),
  };
}
