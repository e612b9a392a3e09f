/** The element's typed events and its tag in HTMLElementTagNameMap (for TypeScript hosts). */
import type { S2MConversation } from './conversation';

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
export type Listener<K extends keyof S2MConversationEvents> = (
  this: S2MConversation,
  ev: S2MConversationEvents[K],
) => unknown;

declare global {
  interface HTMLElementTagNameMap {
    's2m-conversation': S2MConversation;
  }
}
