/**
 * The editor page: open or record a conversation, mark who speaks, generate,
 * watch, export; autosaved. This file only wires the panels in web/app/,
 * each of which owns one part of the page.
 */
import { installExportMenu } from './app/export-menu';
import { installGenerate } from './app/generate';
import { installMarkingImport } from './app/marking-import';
import { loadModel } from './app/model';
import { installOpenAudio } from './app/open-audio';
import { installPlayback } from './app/playback';
import { installProjects, restoreOrSample } from './app/projects';
import { installRecord } from './app/record';
import { seatList } from './app/seats';
import { installStagePanel, resize } from './app/stage-panel';
import { errorText, say } from './app/status';
import { installTestHook } from './app/test-hook';
import { installTimelineControls } from './app/timeline-panel';

window.addEventListener('error', (e) => say(`Unexpected error: ${e.message}`, 'error'));
window.addEventListener('unhandledrejection', (e) => say(`Unexpected error: ${errorText(e.reason)}`, 'error'));

const modelReady = loadModel();
installStagePanel();
installTimelineControls();
installOpenAudio();
installRecord();
installMarkingImport();
installGenerate();
installPlayback();
installExportMenu();
installProjects(modelReady);
installTestHook();

resize();
seatList();
void restoreOrSample(modelReady).finally(() => {
  document.body.dataset.ready = 'true';
});
