import { describe, expect, it } from 'vitest';
import { SeekLog } from '../../web/study/seeks';

/** The audio element as the study page drives it: 'seeked' fires whenever currentTime is set (even to itself). */
function simulate(steps: ('play' | 'end' | 'userSeek')[]): number {
  const seeks = new SeekLog();
  let currentTime = 0;
  let logged = 0;
  const seeked = () => seeks.seeked() && logged++;
  for (const s of steps) {
    if (s === 'play') {
      if (seeks.rewind(currentTime)) {
        currentTime = 0;
        seeked();
      }
      currentTime = 0.01;
    } else if (s === 'end') currentTime = 1;
    else {
      currentTime = 0.5;
      seeked();
    }
  }
  return logged;
}

describe('the study page logs only the participant’s seeks', () => {
  it('a first play rewinds nothing and logs no seek', () => {
    expect(simulate(['play', 'end'])).toBe(0);
  });
  it('replays rewind without logging a seek', () => {
    expect(simulate(['play', 'end', 'play', 'end', 'play'])).toBe(0);
  });
  it('a seek of the participant’s own is logged, before and after a replay', () => {
    expect(simulate(['play', 'userSeek', 'end', 'play', 'userSeek'])).toBe(2);
  });
  it('two rewinds before the first lands fire one event; the next real seek is still logged', () => {
    const seeks = new SeekLog();
    expect(seeks.rewind(0.7)).toBe(true);
    expect(seeks.rewind(0.3)).toBe(true);
    expect(seeks.seeked()).toBe(false);
    expect(seeks.seeked()).toBe(true);
  });
  it('a playhead at the start is not moved', () => {
    expect(new SeekLog().rewind(0)).toBe(false);
  });
});
