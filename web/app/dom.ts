/** The page's fixed elements, looked up once by id. */
export const $ = <T extends HTMLElement = HTMLElement>(id: string): T => {
  const el = document.getElementById(id);
  if (!el) throw new Error(`The page has no #${id}: web/index.html and web/app/ are out of step.`);
  return el as T;
};

export const els = {
  stage: $<HTMLCanvasElement>('stage'),
  timeline: $<HTMLCanvasElement>('timeline'),
  player: $<HTMLAudioElement>('player'),
  generate: $<HTMLButtonElement>('generate'),
  cancel: $<HTMLButtonElement>('cancel'),
  take: $<HTMLButtonElement>('take'),
  play: $<HTMLButtonElement>('play'),
  progress: $<HTMLProgressElement>('progress'),
  status: $('status'),
  details: $('status-details'),
  messages: $('messages'),
  badge: $('model-badge'),
  saveState: $('save-state'),
  stopJob: $<HTMLButtonElement>('stop-job'),
  sampleAbout: $('sample-about'),
  snap: $<HTMLInputElement>('snap'),
};

/** Call `use` with the files picked in input #id, then reset the input (so the same file can be picked again). */
export function onFiles(id: string, use: (files: File[]) => Promise<void> | void): void {
  $<HTMLInputElement>(id).addEventListener('change', (ev) => {
    const input = ev.target as HTMLInputElement;
    const files = [...(input.files ?? [])];
    input.value = '';
    if (files.length) void use(files);
  });
}
