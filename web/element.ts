/** The element's demo page (web/element.html): register it; the page's markup does the rest. */
import { defineS2MConversation, liveClients, modelLoads } from '../src/element/conversation';

defineS2MConversation();
(window as unknown as { __element: unknown }).__element = { modelLoads, liveClients };
