/** `import 's2m-net-web/element'`: registers <s2m-conversation> (the package's side-effect entry). */
import { defineS2MConversation } from './conversation';

defineS2MConversation();
