/**
 * Which of the audio element's 'seeked' events are the participant's own: the page's rewind before each play is
 * not. Setting currentTime fires 'seeked' even when the playhead does not move, so the page rewinds only a
 * playhead that is not at the start (the first play moves nothing and fires nothing), and the one 'seeked' that
 * follows its own rewind is not logged (a second rewind before it lands fires one event, not two).
 */
export class SeekLog {
  private rewinding = false;

  /** Whether the page must move the playhead to the start before a play (it then expects its own 'seeked'). */
  rewind(currentTime: number): boolean {
    if (currentTime === 0) return false;
    this.rewinding = true;
    return true;
  }

  /** A 'seeked' event: true when it is the participant's seek (to be logged), false for the page's rewind. */
  seeked(): boolean {
    if (!this.rewinding) return true;
    this.rewinding = false;
    return false;
  }
}
