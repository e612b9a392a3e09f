/**
 * The npm package's entry (s2m-net-web): the element, the client and the pieces a page composes. Runtime assets
 * (ORT WASM, the bundled model, the VAD model) are fetched from an assets base URL: the page's folder by default
 * (copied there by `npx s2m-net-web-assets public/`), or any URL given to the element's `assets` attribute.
 */

export { S2MUsageError } from './api/usage-error';
export { AudioDecodeError, type DecodedAudio, decodeAudio } from './audio/decode';
export type { StageAvatar } from './avatar/avatar';
export { AvatarError, loadVrmAvatar } from './avatar/vrm';
export { defineS2MConversation, S2MConversation } from './element/conversation';
export { writeBvh } from './formats/bvh';
export { channelsCsv, channelsJson } from './formats/channels';
export { writeGlb } from './formats/gltf';
export { type CreateOptions, S2MClient } from './inference/client';
export type { GenerateOptions, Generation, PrepareOptions, Recording } from './inference/recording';
export { checkStreams, LiveError, type LiveOptions, LiveSession } from './live/session';
export { describeModel } from './model/describe';
export { type ModelMeta, ModelMetaError } from './model/meta';
export { type MotionClip, sampleClip } from './motion/clip';
export { lookedAt } from './motion/gaze';
export { MarkingError, rasterizeMarking, type Segment } from './motion/marking';
export { CAMERA_PRESETS, type CameraPreset, Stage } from './stage/stage';
export { formatAudacity, formatCsv, LabelError, parseLabels } from './timeline/labels';
export { VadClient } from './vad/client';
