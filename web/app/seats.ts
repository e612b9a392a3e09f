/** The avatars panel: who sits in each seat (the built-in avatar or the user's VRM). */
import { PEOPLE } from '../../src/contracts';
import type { Project } from '../../src/project/project';
import { builtInAvatar, PERSON_COLORS } from '../../src/stage/stage';
import { persist } from './autosave';
import { $ } from './dom';
import { fileOf } from './open-audio';
import { stage } from './services';
import { state } from './state';
import { clearMessages, errorText, say, setProgress } from './status';

const hex = (c: number) => `#${c.toString(16).padStart(6, '0')}`;

function seatRow(p: number): HTMLElement {
  const row = document.createElement('div');
  row.className = 'seat';
  const dot = document.createElement('span');
  dot.className = 'dot';
  dot.style.background = hex(PERSON_COLORS[p]);
  const name = document.createElement('span');
  name.textContent = `P${p + 1}: ${stage.avatars[p].label}`;
  name.id = `seat-label-${p}`;
  const pick = document.createElement('label');
  pick.className = 'button';
  pick.textContent = 'VRM…';
  const input = document.createElement('input');
  input.type = 'file';
  input.accept = '.vrm,.glb,model/gltf-binary';
  input.id = `vrm-${p}`;
  input.setAttribute('aria-label', `Load a VRM avatar for P${p + 1}`);
  input.addEventListener('change', async () => {
    const f = input.files?.[0];
    input.value = '';
    if (!f) return;
    clearMessages();
    await setAvatar(p, { kind: 'vrm', file: await fileOf(f) });
  });
  pick.append(input);
  const reset = document.createElement('button');
  reset.type = 'button';
  reset.textContent = 'Built-in';
  reset.setAttribute('aria-label', `Use the built-in avatar for P${p + 1}`);
  reset.addEventListener('click', () => void setAvatar(p, { kind: 'procedural' }));
  row.append(dot, name, pick, reset);
  return row;
}

export function seatList(): void {
  $('seat-list').replaceChildren(...Array.from({ length: PEOPLE }, (_, p) => seatRow(p)));
}

/** Put `choice` in seat p; a VRM that cannot be used leaves the seat as it was. */
export async function setAvatar(p: number, choice: Project['avatars'][number]): Promise<void> {
  try {
    if (choice.kind === 'vrm') {
      setProgress(-1, `Loading ${choice.file.name}…`);
      const { loadVrmAvatar } = await import('../../src/avatar/vrm'); // three-vrm loads only when a VRM is used
      stage.setAvatar(p, await loadVrmAvatar(choice.file.bytes, choice.file.name));
      setProgress(null, `P${p + 1} is now ${stage.avatars[p].label}.`);
      const miss = stage.avatars[p].missingExpressions ?? [];
      if (miss.length)
        say(
          `${choice.file.name} has no ${miss.join(', ')} expression${miss.length > 1 ? 's' : ''}: the face skips ${miss.length > 1 ? 'them' : 'it'}; the body and the rest of the face move as usual.`,
          'warn',
        );
    } else stage.setAvatar(p, builtInAvatar(p));
    state.project.avatars[p] = choice;
    persist('avatars');
  } catch (e) {
    setProgress(null, '');
    say(errorText(e), 'error');
  }
  seatList();
}

/** Every seat back to the built-in avatar. */
export function resetSeats(): void {
  for (let p = 0; p < PEOPLE; p++)
    if (state.project.avatars[p].kind !== 'procedural') stage.setAvatar(p, builtInAvatar(p));
  seatList();
}
