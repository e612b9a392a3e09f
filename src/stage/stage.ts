/**
 * The three.js stage: three avatars at the seats of the motion layout, facing
 * the centre; lights, floor, camera presets, orbit control, a marker over
 * whoever speaks. The page calls render(t) with the audio clock's time.
 */
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { CHANNELS, PEOPLE, seatPosition, layout } from '../contracts';
import { buildAvatar, type Avatar } from '../avatar/rig';
import { applyPose } from '../avatar/driver';
import { sampleClip, type MotionClip } from '../motion/clip';

/** The paper's colours: red, green, yellow. */
export const PERSON_COLORS = [0xd9534f, 0x4caf50, 0xf2c230];

export type CameraPreset = 'overview' | 'p0' | 'p1' | 'p2';

export class Stage {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera = new THREE.PerspectiveCamera(40, 16 / 9, 0.05, 50);
  readonly avatars: Avatar[] = [];
  private readonly controls: OrbitControls;
  private readonly markers: THREE.Mesh[] = [];
  private clip: MotionClip | null = null;
  private marking: Float32Array | null = null;
  private readonly pose = new Float32Array(CHANNELS);

  constructor(readonly canvas: HTMLCanvasElement) {
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(2, globalThis.devicePixelRatio ?? 1));
    this.renderer.shadowMap.enabled = true;
    this.scene.background = new THREE.Color(0x1d2330);
    this.scene.add(new THREE.HemisphereLight(0xdfe8ff, 0x3a3028, 1.4));
    const sun = new THREE.DirectionalLight(0xffffff, 2.2);
    sun.position.set(2, 4, 3);
    sun.castShadow = true;
    sun.shadow.mapSize.set(1024, 1024);
    this.scene.add(sun);
    const floor = new THREE.Mesh(new THREE.CircleGeometry(3, 48), new THREE.MeshStandardMaterial({ color: 0x39414f, roughness: 0.9 }));
    floor.rotation.x = -Math.PI / 2;
    floor.receiveShadow = true;
    this.scene.add(floor);
    for (let p = 0; p < PEOPLE; p++) {
      const a = buildAvatar(PERSON_COLORS[p]);
      const [x, y, z] = seatPosition(p);
      a.root.position.set(x, y, z);
      a.root.rotation.y = ((layout.seats.azimuthDeg[p] + 180) * Math.PI) / 180; // face the centre
      this.scene.add(a.root);
      this.avatars.push(a);
      const m = new THREE.Mesh(new THREE.ConeGeometry(0.05, 0.1, 16), new THREE.MeshBasicMaterial({ color: PERSON_COLORS[p] }));
      m.rotation.x = Math.PI;
      m.position.set(x, 1.85, z);
      m.visible = false;
      this.scene.add(m);
      this.markers.push(m);
    }
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.set(0, 1.2, 0);
    this.setCamera('overview');
  }

  setCamera(preset: CameraPreset): void {
    if (preset === 'overview') {
      this.camera.position.set(0, 2.1, 3.2);
      this.controls.target.set(0, 1.2, 0);
    } else {
      const p = Number(preset.slice(1));
      const [x, , z] = seatPosition(p);
      // In front of p's face, looking back at it.
      this.camera.position.set(x * 0.2, 1.55, z * 0.2);
      this.controls.target.set(x, 1.5, z);
    }
    this.controls.update();
  }

  setMotion(clip: MotionClip | null, marking: Float32Array | null): void {
    this.clip = clip;
    this.marking = marking;
  }

  resize(width: number, height: number): void {
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
  }

  /** Pose everyone for time t (seconds) and draw. */
  render(t: number): void {
    const k = Math.floor(t * layout.fps);
    for (let p = 0; p < PEOPLE; p++) {
      const a = this.avatars[p];
      if (this.clip && this.clip.frames > 0) applyPose((n) => a.bones.get(n), sampleClip(this.clip, p, t, this.pose));
      this.markers[p].visible = !!this.marking && k >= 0 && k * PEOPLE < this.marking.length && this.marking[k * PEOPLE + p] > 0.5;
    }
    this.renderer.render(this.scene, this.camera);
  }
}
