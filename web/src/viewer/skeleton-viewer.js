// A three.js view of skeletons. It knows nothing about wasm or SQL: it takes flat typed
// arrays (frames × joints × 3 positions, metres, y up) and parent indices, and draws
// joints and bones as instanced meshes. The render loop allocates nothing per frame.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

export const PALETTE = {
  background: 0x16202c,
  groundTruth: 0xe0453a,
  reconstruction: 0x3a7be0,
  baseline: 0x3aa655,
  joint: 0xf2f2f2,
};

const BONE_RADIUS_M = 0.022;
const JOINT_RADIUS_M = 0.032;
const Y_AXIS = new THREE.Vector3(0, 1, 0);
const GROUND_SIZE_M = 200;

/** One 1 m × 1 m grid cell, repeated over the floor. */
function gridTexture() {
  const size = 128;
  const canvas = document.createElement('canvas');
  canvas.width = canvas.height = size;
  const ctx = canvas.getContext('2d');
  ctx.fillStyle = '#1b2633';
  ctx.fillRect(0, 0, size, size);
  ctx.fillStyle = '#3a4a5c';
  ctx.fillRect(0, 0, size, 2);
  ctx.fillRect(0, 0, 2, size);
  const texture = new THREE.CanvasTexture(canvas);
  texture.wrapS = texture.wrapT = THREE.RepeatWrapping;
  texture.colorSpace = THREE.SRGBColorSpace;
  texture.anisotropy = 8;
  return texture;
}

export class SkeletonViewer {
  /** @param {HTMLElement} container */
  constructor(container) {
    this.container = container;
    this.motion = null;
    this.playing = true;
    this.follow = true;
    this.speed = 1;
    this.timeS = 0;
    this.lastNowMs = null;
    this.frame = 0;
    this.onFrame = null;
    this.contextLost = false;

    this.renderer = new THREE.WebGLRenderer({ antialias: true, powerPreference: 'high-performance' });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = THREE.PCFShadowMap;
    this.canvas = this.renderer.domElement;
    this.canvas.setAttribute('aria-label', '3D skeleton view');
    container.append(this.canvas);

    this.scene = new THREE.Scene();
    // On the scene, not the renderer: it is re-applied every frame, so it survives a
    // lost and restored WebGL context.
    this.scene.background = new THREE.Color(PALETTE.background);
    this.scene.fog = new THREE.Fog(PALETTE.background, 12, 30);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.05, 100);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.enableDamping = true;
    this.#buildStage();
    this.resetView();

    this.#tmp = {
      a: new THREE.Vector3(),
      b: new THREE.Vector3(),
      dir: new THREE.Vector3(),
      q: new THREE.Quaternion(),
      s: new THREE.Vector3(),
      m: new THREE.Matrix4(),
      root: new THREE.Vector3(),
      delta: new THREE.Vector3(),
    };

    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.canvas.addEventListener('webglcontextlost', (e) => {
      e.preventDefault();
      this.contextLost = true;
      container.dataset.context = 'lost';
    });
    this.canvas.addEventListener('webglcontextrestored', () => {
      this.contextLost = false;
      container.dataset.context = 'ok';
      this.#applyFrame(this.frame);
    });
    this.resize();
    this.renderer.setAnimationLoop((now) => this.#tick(now));
  }

  #tmp;

  #buildStage() {
    this.scene.add(new THREE.HemisphereLight(0xdfe8f5, 0x2a3340, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 2.2);
    sun.position.set(3, 6, 2);
    sun.castShadow = true;
    sun.shadow.mapSize.set(1024, 1024);
    Object.assign(sun.shadow.camera, { left: -3, right: 3, top: 3, bottom: -3, near: 0.5, far: 20 });
    this.sun = sun;
    this.scene.add(sun, sun.target);
    // The floor: a 1 m grid drawn into a texture on a shadow-receiving plane (long
    // GL_LINES crossing behind the camera are dropped by some rasterisers).
    const ground = new THREE.Mesh(
      new THREE.PlaneGeometry(GROUND_SIZE_M, GROUND_SIZE_M),
      new THREE.MeshStandardMaterial({ map: gridTexture(), roughness: 1, metalness: 0 }),
    );
    ground.material.map.repeat.set(GROUND_SIZE_M, GROUND_SIZE_M);
    ground.rotation.x = -Math.PI / 2;
    ground.receiveShadow = true;
    this.scene.add(ground);
  }

  /**
   * @param {{parents: Int32Array, names?: string[], positions: Float32Array, frames: number, rateHz: number, color?: number, name?: string}} motion
   */
  setMotion(motion) {
    const joints = motion.parents.length;
    if (motion.positions.length !== motion.frames * joints * 3) {
      throw new Error(`viewer: ${motion.positions.length} position values do not make ${motion.frames} frames of ${joints} joints`);
    }
    this.#clearMotion();
    const bones = [];
    for (let j = 0; j < joints; j++) if (motion.parents[j] >= 0) bones.push(j);
    const color = motion.color ?? PALETTE.groundTruth;
    const jointMesh = new THREE.InstancedMesh(
      new THREE.SphereGeometry(JOINT_RADIUS_M, 16, 12),
      new THREE.MeshStandardMaterial({ color: PALETTE.joint, roughness: 0.5 }),
      joints,
    );
    const boneGeometry = new THREE.CylinderGeometry(BONE_RADIUS_M, BONE_RADIUS_M, 1, 12);
    boneGeometry.translate(0, 0.5, 0); // base at the parent joint, unit length along +y
    const boneMesh = new THREE.InstancedMesh(boneGeometry, new THREE.MeshStandardMaterial({ color, roughness: 0.45 }), bones.length);
    for (const mesh of [jointMesh, boneMesh]) {
      mesh.castShadow = true;
      mesh.frustumCulled = false;
      mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
      this.scene.add(mesh);
    }
    this.motion = { ...motion, joints, bones: Int32Array.from(bones), jointMesh, boneMesh };
    this.timeS = 0;
    this.#applyFrame(0);
    this.resetView();
  }

  #clearMotion() {
    if (!this.motion) return;
    for (const mesh of [this.motion.jointMesh, this.motion.boneMesh]) {
      this.scene.remove(mesh);
      mesh.geometry.dispose();
      mesh.material.dispose();
      mesh.dispose();
    }
    this.motion = null;
  }

  get frameCount() {
    return this.motion?.frames ?? 0;
  }

  setFrame(frame) {
    if (!this.motion) return;
    const f = ((Math.round(frame) % this.motion.frames) + this.motion.frames) % this.motion.frames;
    this.timeS = f / this.motion.rateHz;
    this.#applyFrame(f);
  }

  #applyFrame(f) {
    const m = this.motion;
    if (!m) return;
    this.frame = f;
    const t = this.#tmp;
    const p = m.positions;
    const base = f * m.joints * 3;
    t.s.set(1, 1, 1);
    t.q.identity();
    for (let j = 0; j < m.joints; j++) {
      t.a.set(p[base + 3 * j], p[base + 3 * j + 1], p[base + 3 * j + 2]);
      t.m.compose(t.a, t.q, t.s);
      m.jointMesh.setMatrixAt(j, t.m);
    }
    for (let i = 0; i < m.bones.length; i++) {
      const j = m.bones[i];
      const parent = m.parents[j];
      t.a.set(p[base + 3 * parent], p[base + 3 * parent + 1], p[base + 3 * parent + 2]);
      t.b.set(p[base + 3 * j], p[base + 3 * j + 1], p[base + 3 * j + 2]);
      t.dir.subVectors(t.b, t.a);
      const length = t.dir.length();
      if (length > 1e-9) t.dir.divideScalar(length);
      else t.dir.copy(Y_AXIS);
      t.q.setFromUnitVectors(Y_AXIS, t.dir);
      t.s.set(1, Math.max(length, 1e-6), 1);
      t.m.compose(t.a, t.q, t.s);
      m.boneMesh.setMatrixAt(i, t.m);
    }
    m.jointMesh.instanceMatrix.needsUpdate = true;
    m.boneMesh.instanceMatrix.needsUpdate = true;
    // Root (joint 0) drives the follow camera and the shadow.
    t.root.set(p[base], 0, p[base + 2]);
    if (this.follow) {
      t.delta.subVectors(t.root, this.controls.target).setY(0);
      this.controls.target.add(t.delta);
      this.camera.position.add(t.delta);
    }
    this.sun.position.set(t.root.x + 3, 6, t.root.z + 2);
    this.sun.target.position.copy(t.root);
    this.onFrame?.(f);
  }

  #tick(nowMs) {
    if (this.contextLost) return;
    const dtS = this.lastNowMs === null ? 0 : Math.min((nowMs - this.lastNowMs) / 1000, 0.25);
    this.lastNowMs = nowMs;
    const m = this.motion;
    if (m && this.playing) {
      this.timeS = (this.timeS + dtS * this.speed) % (m.frames / m.rateHz);
      const f = Math.min(Math.floor(this.timeS * m.rateHz), m.frames - 1);
      if (f !== this.frame) this.#applyFrame(f);
    }
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
  }

  resetView() {
    const target = this.motion ? this.#tmp.root : new THREE.Vector3(0, 0, 0);
    this.controls.target.set(target.x, 0.9, target.z);
    this.camera.position.set(target.x + 3.2, 1.8, target.z + 3.6);
    this.controls.update();
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setSize(w, h, true);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  /** Renders once and counts pixels: how many differ from the background, and how many
   * carry the bone colour (for tests and for a quick health check in the console). */
  pixelStats() {
    this.renderer.render(this.scene, this.camera);
    const gl = this.renderer.getContext();
    const w = gl.drawingBufferWidth;
    const h = gl.drawingBufferHeight;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    // Compare in sRGB bytes, as the canvas stores them (THREE.Color holds linear values).
    const bgHex = PALETTE.background;
    const [br, bgG, bb] = [(bgHex >> 16) & 255, (bgHex >> 8) & 255, bgHex & 255];
    const bone = this.motion?.boneMesh.material.color.getRGB(new THREE.Color(), THREE.SRGBColorSpace) ?? new THREE.Color(PALETTE.groundTruth);
    // Lit bones keep the hue of their colour: its dominant channel stays ahead of the
    // other two by a margin.
    const boneRgb = [bone.r, bone.g, bone.b];
    const main = boneRgb.indexOf(Math.max(...boneRgb));
    const [o1, o2] = [0, 1, 2].filter((c) => c !== main);
    let nonBackground = 0;
    let boneLike = 0;
    for (let i = 0; i < px.length; i += 4) {
      if (Math.abs(px[i] - br) + Math.abs(px[i + 1] - bgG) + Math.abs(px[i + 2] - bb) > 24) nonBackground++;
      if (px[i + main] > px[i + o1] + 40 && px[i + main] > px[i + o2] + 40) boneLike++;
    }
    return { width: w, height: h, nonBackground, boneLike };
  }

  dispose() {
    this.renderer.setAnimationLoop(null);
    this.resizeObserver.disconnect();
    this.#clearMotion();
    this.controls.dispose();
    this.renderer.dispose();
    this.canvas.remove();
  }
}
