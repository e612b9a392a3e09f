/** Loading the bundled model (models/manifest.json names the default) and saying what it is. */
import { describeModel, plainModelLine } from '../../src/model/describe';
import { $, els } from './dom';
import { refreshButtons } from './motion';
import { client } from './services';
import { errorText, say } from './status';

export async function loadModel(): Promise<void> {
  void client.warmUp().catch(() => {}); // the feature Workers compile while the model loads
  try {
    const res = await fetch('models/manifest.json');
    if (!res.ok) throw new Error('models/manifest.json is missing from this build (public/models/ holds the model).');
    const manifest = (await res.json()) as { default: string };
    const meta = await client.load(`models/${manifest.default}`, document.baseURI);
    performance.mark('s2m:model-ready'); // npm run bench:visit reads these marks
    void client.warmUpWhenIdle(); // the feature Workers' every path, once the sample or restored work is done
    els.badge.textContent = `${meta.trained ? 'model' : 'untrained model'}: ${meta.name} (${meta.variant})`;
    els.badge.title = describeModel(meta);
    els.badge.classList.toggle('untrained', !meta.trained);
    const threads = client.threads === 1 ? 'one Worker' : `${client.threads} Workers, one thread each`;
    $('model-plain').textContent = plainModelLine(meta);
    $('model-about').textContent =
      `${describeModel(meta)}. Inference runs in your browser (onnxruntime-web, WASM, ${threads}).`;
    if (!globalThis.crossOriginIsolated)
      // beside the model line (messages are cleared when a recording opens; this stays true while the page is open)
      $('model-plain').textContent +=
        ' This site is not cross-origin isolated (its host does not send the COOP/COEP headers), so each Worker gets its own copy of the audio instead of sharing it: long recordings take more memory. docs/deployment.md in the project lists the headers for common hosts.';
  } catch (e) {
    els.badge.textContent = 'model failed to load';
    say(`The model could not be loaded: ${errorText(e)}`, 'error');
  }
  refreshButtons();
}
