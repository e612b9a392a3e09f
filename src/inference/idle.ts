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

  /** Resolves once nothing has been in flight for `quietMs`. */
  async quiet(quietMs: number): Promise<void> {
    for (;;) {
      const waited = performance.now() - this.last;
      if (this.inFlight === 0 && waited >= quietMs) return;
      await new Promise((r) => setTimeout(r, this.inFlight === 0 ? quietMs - waited : quietMs));
    }
  }
}
