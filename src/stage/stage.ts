/**
 * The three.js stage: three avatars at the seats of the motion layout, facing
 * the centre; lights, floor, camera presets, orbit control, a marker over
 * whoever speaks. The page calls render(t) with the audio clock's time.
 */
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { proceduralAvatar, type StageAvatar } from '../avatar/avatar';
import { CHANNELS, layout, PEOPLE, seatFacingRad, seatPosition } from '../contracts';
import { checkClip, type MotionClip, sampleClip } from '../motion/clip';
import { gazeRay } from '../motion/gaze';
import { ALL_ON, applyLife, FACE_DIM, faceAt, type Life, type LifeToggles } from '../motion/life';

/** How long the stage keeps drawing after its last change (ms): a VRM's spring bones come to rest. */
const SETTLE_MS = 1000;

/** The paper's colours: red, green, yellow. */
export const PERSON_COLORS = [0xd9534f, 0x4caf50, 0xf2c230];
/** Each built-in character's skin and hair (varied, so the three read as different people). */
export const PERSON_LOOKS = [
  { skin: 0xe8c4a0, hair: 0x3b2a1e },
  { skin: 0x8d5a3b, hair: 0x16130f },
  { skin: 0xc99470, hair: 0x6b4a2b },
];

/** Seat p's built-in character. */
export function builtInAvatar(p: number): StageAvatar {
  return proceduralAvatar(PERSON_COLORS[p], PERSON_LOOKS[p]);
}

/** overview; `shoulderN`: over N's shoulder toward the other two; `closeN`: N's face. */
export const CAMERA_PRESETS = [
  'overview',
  'shoulder0',
  'shoulder1',
  'shoulder2',
  'close0',
  'close1',
  'close2',
] as const;
export type CameraPreset = (typeof CAMERA_PRESETS)[number];

function rendererName(gl: WebGLRenderingContext | WebGL2RenderingContext): string {
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  return String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER) ?? '');
}

let softwareProbe: boolean | undefined;

/**
 * Whether this browser draws WebGL in software (SwiftShader, llvmpipe: no GPU, or one it blocks), asked once of a
 * throwaway context: the stage's own renderer must know before it is created (multisampling is fixed then).
 */
export function softwareWebGL(): boolean {
  if (softwareProbe !== undefined) return softwareProbe;
  const gl =
    document.createElement('canvas').getContext('webgl2') ?? document.createElement('canvas').getContext('webgl');
  softwareProbe = !!gl && /swiftshader|llvmpipe|software/i.test(rendererName(gl));
  gl?.getExtension('WEBGL_lose_context')?.loseContext();
  return softwareProbe;
}

/** The lights (sky, sun with shadows, rim) and the floor. */
function lightScene(scene: THREE.Scene): void {
  scene.add(new THREE.HemisphereLight(0xdfe8ff, 0x3a3028, 1.4));
  const sun = new THREE.DirectionalLight(0xffffff, 2.2);
  sun.position.set(2, 4, 3);
  sun.castShadow = true;
  sun.shadow.mapSize.set(1024, 1024);
  scene.add(sun);
  const rim = new THREE.DirectionalLight(0x9fb8ff, 0.8);
  rim.position.set(-3, 2.5, -3);
  scene.add(rim);
  const floor = new THREE.Mesh(
    new THREE.CircleGeometry(3, 48),
    new THREE.MeshStandardMaterial({ color: 0x39414f, roughness: 0.9 }),
  );
  floor.rotation.x = -Math.PI / 2;
  floor.receiveShadow = true;
  scene.add(floor);
}

/** The ring on the floor of seat p, in its person's colour. */
function seatRing(p: number): THREE.Mesh {
  const ring = new THREE.Mesh(
    new THREE.RingGeometry(0.3, 0.34, 40),
    new THREE.MeshBasicMaterial({ color: PERSON_COLORS[p], transparent: true, opacity: 0.6 }),
  );
  ring.rotation.x = -Math.PI / 2;
  ring.position.y = 0.005;
  return ring;
}

/** The cone over seat p (at x, z) shown while p speaks; hidden. */
function speakerMarker(p: number, x: number, z: number): THREE.Mesh {
  const m = new THREE.Mesh(
    new THREE.ConeGeometry(0.05, 0.1, 16),
    new THREE.MeshBasicMaterial({ color: PERSON_COLORS[p] }),
  );
  m.rotation.x = Math.PI;
  m.position.set(x, 1.9, z);
  m.visible = false;
  return m;
}

/** The arrow of p's gaze; hidden. */
function gazeArrow(p: number): THREE.ArrowHelper {
  const arrow = new THREE.ArrowHelper(
    new THREE.Vector3(0, 0, 1),
    new THREE.Vector3(),
    0.9,
    PERSON_COLORS[p],
    0.07,
    0.035,
  );
  arrow.visible = false;
  return arrow;
}

export class Stage {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera = new THREE.PerspectiveCamera(40, 16 / 9, 0.05, 50);
  readonly avatars: StageAvatar[] = [];
  readonly controls: OrbitControls;
  /** The last preset chosen (the camera may have been orbited since). */
  preset: CameraPreset = 'overview';
  private readonly seats: THREE.Group[] = [];
  private readonly markers: THREE.Mesh[] = [];
  private clip: MotionClip | null = null;
  private marking: Float32Array | null = null;
  private readonly pose = new Float32Array(CHANNELS);
  private life: Life | null = null;
  private readonly faceBuf = new Float32Array(FACE_DIM);
  /** Which parts of the face and idle life are shown (all by default). */
  private toggles: LifeToggles = { ...ALL_ON };
  private lastRender = performance.now();
  private readonly gazeArrows: THREE.ArrowHelper[] = [];
  /** The browser draws WebGL in software (no GPU): shadows and multisampling are off, one pixel per CSS pixel. */
  readonly software: boolean;
  private gazeShown = false;
  /** The time last drawn, and until when (performance.now()) every call draws even at the same time. */
  private drawnT = Number.NaN;
  private drawUntil = 0;
  private dirty = true; // changed since the last draw

  constructor(readonly canvas: HTMLCanvasElement) {
    // Software WebGL spends most of a frame on the shadow map and the multisampled buffer, holding the main thread
    // that live mode and the audio UI need: neither there, and no more pixels than CSS pixels (npm run bench:stage).
    this.software = softwareWebGL();
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: !this.software, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(this.software ? 1 : Math.min(2, globalThis.devicePixelRatio ?? 1));
    this.renderer.shadowMap.enabled = !this.software;
    this.scene.background = new THREE.Color(0x1d2330);
    lightScene(this.scene);
    for (let p = 0; p < PEOPLE; p++) this.addSeat(p);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.addEventListener('change', () => this.invalidate());
    this.controls.target.set(0, 1.2, 0);
    this.setCamera('overview');
  }

  /** Seat p facing the centre, with its ring, its speaker marker, its gaze arrow and its built-in avatar. */
  private addSeat(p: number): void {
    const seat = new THREE.Group();
    const [x, y, z] = seatPosition(p);
    seat.position.set(x, y, z);
    seat.rotation.y = seatFacingRad(p); // face the centre
    this.scene.add(seat);
    this.seats.push(seat);
    seat.add(seatRing(p));
    const m = speakerMarker(p, x, z);
    this.scene.add(m);
    this.markers.push(m);
    const arrow = gazeArrow(p);
    this.scene.add(arrow);
    this.gazeArrows.push(arrow);
    this.avatars.push(builtInAvatar(p));
    seat.add(this.avatars[p].root);
  }

  /** Show where each interlocutor looks (an arrow from between the eyes). */
  get showGaze(): boolean {
    return this.gazeShown;
  }
  set showGaze(on: boolean) {
    this.gazeShown = on;
    this.invalidate();
  }

  /**
   * Draw on the next render() calls even if the time has not moved: something on the stage changed. The stage
   * draws only when its picture can change (the time moved, or once after a change, and for `ms` after it while a
   * VRM's spring bones settle), not on every animation frame: a paused stage costs no CPU or GPU, which in software
   * WebGL is most of a core, taken from the feature and inference Workers (and from the page's own start: drawing
   * built-in avatars for a second after each change while the sample loaded held the main thread ~1 s).
   */
  invalidate(ms = this.avatars.some((a) => a.kind === 'vrm') ? SETTLE_MS : 0): void {
    this.dirty = true;
    this.drawUntil = Math.max(this.drawUntil, performance.now() + ms);
  }

  /** Free the avatars and the WebGL context (the canvas is left to its owner). */
  dispose(): void {
    for (const a of this.avatars) a.dispose();
    this.controls.dispose();
    this.renderer.dispose();
    this.renderer.forceContextLoss();
  }

  /** Put an avatar on seat p (the previous one is disposed). */
  setAvatar(p: number, avatar: StageAvatar): void {
    const old = this.avatars[p];
    this.seats[p].remove(old.root);
    old.dispose();
    this.avatars[p] = avatar;
    this.seats[p].add(avatar.root);
    this.invalidate();
  }

  setCamera(preset: CameraPreset): void {
    this.preset = preset;
    if (preset === 'overview') {
      this.camera.position.set(0, 2.25, 3.9);
      this.controls.target.set(0, 1.2, 0);
    } else {
      const p = Number(preset.slice(-1));
      const [x, , z] = seatPosition(p);
      if (preset.startsWith('close')) {
        // In front of p's face, looking back at it: head and shoulders in frame, the face a little above centre.
        this.camera.position.set(x * 0.1, 1.6, z * 0.1);
        this.controls.target.set(x, 1.53, z);
      } else {
        // Behind and above p's shoulder, looking at the middle of the other two.
        const len = Math.hypot(x, z) || 1;
        const side = new THREE.Vector3(-z / len, 0, x / len).multiplyScalar(0.55);
        this.camera.position.set(x * 2.0 + side.x, 1.95, z * 2.0 + side.z);
        const others = [0, 1, 2].filter((q) => q !== p).map((q) => seatPosition(q));
        this.controls.target.set((others[0][0] + others[1][0]) / 2, 1.35, (others[0][2] + others[1][2]) / 2);
      }
    }
    this.controls.update();
    this.invalidate();
  }

  /**
   * Show `clip` (a generation's, or null: everyone at rest) with the marking and the face and idle life it carries
   * (src/motion/life.ts). An S2MUsageError names a clip whose data or marking does not fit its frames.
   */
  setMotion(clip: MotionClip | null): void {
    if (clip) checkClip(clip);
    this.clip = clip;
    this.marking = clip?.marking ?? null;
    this.life = clip?.life ?? null;
    if (!clip || clip.frames === 0) {
      // no motion: everyone back to the rest pose (not frozen in the last recording's last frame)
      this.pose.fill(0);
      for (const a of this.avatars) {
        a.pose(this.pose);
        a.face(this.faceBuf.fill(0));
      }
    }
    this.invalidate();
  }

  /** Turn mouths, blinks (with the gaze micro-saccades) or breathing on or off. */
  setLifeToggles(t: Partial<LifeToggles>): void {
    this.toggles = { ...this.toggles, ...t };
    this.invalidate();
  }

  get lifeToggles(): LifeToggles {
    return { ...this.toggles };
  }

  /** Person p's face weights as last shown (for tests and tools). */
  faceWeights(p: number, t: number): Float32Array {
    return faceAt(this.life, p, Math.floor(t * layout.fps), this.toggles, new Float32Array(FACE_DIM));
  }

  resize(width: number, height: number): void {
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.invalidate();
  }

  /** Pose everyone for time t (seconds) and draw, unless the picture would be the one already drawn. */
  render(t: number): void {
    const now = performance.now();
    const dt = Math.min(0.1, (now - this.lastRender) / 1000);
    this.lastRender = now;
    if (t === this.drawnT && !this.dirty && now > this.drawUntil) return;
    if (t !== this.drawnT) this.invalidate();
    this.dirty = false;
    this.drawnT = t;
    const k = Math.floor(t * layout.fps);
    for (let p = 0; p < PEOPLE; p++) {
      const a = this.avatars[p];
      if (this.clip && this.clip.frames > 0) {
        sampleClip(this.clip, p, t, this.pose);
        if (this.life) applyLife(this.pose, this.life, p, k, this.toggles);
        a.pose(this.pose);
        a.face(faceAt(this.life, p, k, this.toggles, this.faceBuf));
      }
      a.update(dt);
      this.updateGaze(p);
      this.markers[p].visible =
        this.preset !== `shoulder${p}` &&
        !!this.marking &&
        k >= 0 &&
        k * PEOPLE < this.marking.length &&
        this.marking[k * PEOPLE + p] > 0.5;
    }
    this.renderer.render(this.scene, this.camera);
  }

  /**
   * Gaze of p in world space from p's 44 channels (the same for every avatar):
   * the one definition, src/motion/gaze.ts (forward kinematics from the seat,
   * the origin between the eyes), as three.js vectors.
   */
  gazeRay(p: number, ch: ArrayLike<number> = this.pose): { origin: THREE.Vector3; dir: THREE.Vector3 } {
    const { origin, dir } = gazeRay(p, ch);
    return { origin: new THREE.Vector3(...origin), dir: new THREE.Vector3(...dir) };
  }

  private updateGaze(p: number): void {
    const arrow = this.gazeArrows[p];
    arrow.visible = this.showGaze && !!this.clip;
    if (!arrow.visible) return;
    const { origin, dir } = this.gazeRay(p);
    arrow.position.copy(origin);
    arrow.setDirection(dir);
  }

  /** The current frame as a PNG. */
  screenshot(): Promise<Blob> {
    return new Promise((resolve, reject) =>
      this.canvas.toBlob((b) => (b ? resolve(b) : reject(new Error('The stage could not be captured.'))), 'image/png'),
    );
  }
}
