/** The sound check: 2–5 beeps (Web Audio) and the count the participant heard; wrong counts may try again. */

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;

/** How many beeps this check plays (also read by the browser test, which cannot hear them). */
export const beepCount = 2 + Math.floor(Math.random() * 4);

export async function soundCheck(): Promise<void> {
  const answers = $('beep-answers');
  answers.replaceChildren(
    answers.querySelector('legend') ?? '',
    ...[1, 2, 3, 4, 5, 6].map((n) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.textContent = String(n);
      b.dataset.n = String(n);
      return b;
    }),
  );
  (window as unknown as { __study: { beeps: number } }).__study.beeps = beepCount;
  $('beeps').onclick = async () => {
    const ctx = new AudioContext();
    for (let i = 0; i < beepCount; i++) {
      const o = ctx.createOscillator();
      const g = ctx.createGain();
      g.gain.value = 0.2;
      o.frequency.value = 660;
      o.connect(g).connect(ctx.destination);
      o.start(ctx.currentTime + 0.2 + i * 0.45);
      o.stop(ctx.currentTime + 0.45 + i * 0.45);
    }
    $('beep-question').hidden = false;
    answers.hidden = false;
  };
  $('beeps').focus();
  await new Promise<void>((resolve) => {
    answers.onclick = (e) => {
      const b = (e.target as HTMLElement).closest('button');
      if (!b) return;
      if (Number(b.dataset.n) === beepCount) resolve();
      else $('beep-feedback').textContent = 'That is not the number played. Check your sound and play them again.';
    };
  });
}
