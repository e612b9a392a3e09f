/** The element's typed events (for TypeScript hosts); its tag in HTMLElementTagNameMap is declared with the element. */

/** The element's events (detail types), for typed addEventListener in TypeScript hosts. */
export interface S2MConversationEvents {
  ready: CustomEvent<{ model: string; variant: string; threads: number }>;
  progress: CustomEvent<{ stage: 'features' | 'motion'; done: number; total: number }>;
  motion: CustomEvent<{ frames: number }>;
  live: CustomEvent<{ first: number; count: number; speaking: number[] }>;
  status: CustomEvent<{ message: string }>;
  avatars: CustomEvent<{ seats: boolean[] }>;
  error: CustomEvent<{ message: string }>;
}
/** A listener of one of the element's events; `this` is the element (T). */
export type Listener<K extends keyof S2MConversationEvents, T extends HTMLElement = HTMLElement> = (
  this: T,
  ev: S2MConversationEvents[K],
) => unknown;
