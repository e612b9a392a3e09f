/** Whether a client has work in flight, and since when it has had none: work of its own can wait for a quiet moment. */
export class IdleWatch {
  private inFlight = 0;
  private last = performance.now();

  /** Counts `p` as work in flight until it settles; returns it. */
  track<T>(p: Promise<T>): Promise<T> {
    this.inFlight++;
    const end = () => {
      this.inFlight--;
      this.last = performance.now();
    };
    p.then(end, end);
    return p;
  }

  /** Counts from now: work that is about to start (a page's next step, untracked here) gets its moment. */
  touch(): void {
    this.last = performance.now();
  }

  /** Resolves once nothing has been in flight for `quietMs`. */
  async quiet(quietMs: number): Promise<void> {
    for (;;) {
      const waited = performance.now() - this.last;
      if (this.inFlight === 0 && waited >= quietMs) return;
      await new Promise((r) => setTimeout(r, this.inFlight === 0 ? quietMs - waited : quietMs));
    }
  }
}
