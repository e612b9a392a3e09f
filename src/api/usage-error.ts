/**
 * API misuse: a call the package cannot honour as made (a disposed client, a clip whose marking does not fit it, a
 * client made with `new`). The message names the call, the problem and the fix; `call` is the call's name.
 */
export class S2MUsageError extends Error {
  override name = 'S2MUsageError';

  constructor(
    /** The call that was misused, e.g. 'Recording.generate'. */
    readonly call: string,
    problem: string,
    fix: string,
  ) {
    super(`${call}: ${problem}. ${fix}`);
  }
}

/** The error a call on a disposed client gets. */
export function disposedError(call: string): S2MUsageError {
  return new S2MUsageError(
    call,
    'the client was disposed (dispose() ended its Workers)',
    'Create another with await S2MClient.create() and prepare the recording again.',
  );
}
