/** The element's demo page (web/element.html): register it; the page's markup does the rest. */
import { defineS2MConversation } from '../src/element/conversation';
import { liveClients, modelLoads } from '../src/element/shared-clients';

defineS2MConversation();
// read by tests/browser/element.test.ts: how often the page loaded a model, how many live clients it holds
(window as unknown as { __element: unknown }).__element = { modelLoads, liveClients };
