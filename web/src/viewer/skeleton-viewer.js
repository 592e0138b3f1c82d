// A three.js view of motions. It knows nothing about wasm or SQL: each motion arrives as
// flat typed arrays — joints as frames × joints × 7 (position in metres, y up, and the
// global quaternion x, y, z, w, the Rust forward kinematics' layout) or × 3 (positions
// only), parent indices and names; markers as frames × markers × 3 — and is drawn with
// instanced meshes (joints, bones, markers, sensor glyphs). Several motions play on one
// clock (seconds), each at its own rate and sync frame, overlaid or side by side. The
// render loop allocates nothing per frame.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { frameAt, glyphFrame, markerFrame, poseFrame, scratch } from './pose.js';
import {
  PALETTE, JOINT_RADIUS_M, GLYPH_SIZE_M, SIDE_BY_SIDE_M, FRAME_SAMPLES,
  cylinder, discTexture, buildEntry, buildStage, countPixels, ringStats,
} from './meshes.js';

export { PALETTE, DISTINCT, COMPARISON } from './meshes.js';

/** @typedef {import('./meshes.js').MotionInput} MotionInput */

export class SkeletonViewer {
  /** @param {HTMLElement} container */
  constructor(container) {
    this.container = container;
    /** @type {any[]} */
    this.entries = [];
    this.playing = true;
    this.loop = true;
    this.follow = true;
    this.speed = 1;
    this.layout = 'overlay';
    this.timeS = 0;
    this.startS = 0;
    this.endS = 0;
    this.lastNowMs = null;
    this.frame = 0;
    /** Called with the clock time whenever the shown frame changes. */
    this.onTime = null;
    /** Called with (label, clientX, clientY) over a marker or sensor, (null) elsewhere. */
    this.onHover = null;
    /** Called when playback reaches the end without loop. */
    this.onEnded = null;
    this.contextLost = false;
    this.frameMs = new Float64Array(FRAME_SAMPLES);
    /** Main-thread time of each tick (clock, instance matrices, draw calls), ms. */
    this.workMs = new Float64Array(FRAME_SAMPLES);
    this.frameCount = 0;

    this.renderer = new THREE.WebGLRenderer({ antialias: true, powerPreference: 'high-performance' });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = THREE.PCFShadowMap;
    this.canvas = this.renderer.domElement;
    this.canvas.setAttribute('aria-label', '3D motion view');
    container.append(this.canvas);

    this.scene = new THREE.Scene();
    // On the scene, not the renderer: it is re-applied every frame, so it survives a
    // lost and restored WebGL context.
    this.scene.background = new THREE.Color(PALETTE.background);
    this.scene.fog = new THREE.Fog(PALETTE.background, 14, 34);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.05, 120);
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.enableDamping = true;
    Object.assign(this, buildStage(this.scene));
    this.quality = 'high';
    this.qualityMode = 'auto';
    this.autoFrom = 0;

    this.#t = scratch();
    this.#centre = new THREE.Vector3();
    this.#delta = new THREE.Vector3();
    this.#box = new THREE.Box3();
    this.#pointer = new THREE.Vector2();
    this.#raycaster = new THREE.Raycaster();
    this.#shared = {
      // Per quality level: software rasterisers pay for every triangle of every instance.
      joint: { high: new THREE.SphereGeometry(JOINT_RADIUS_M, 14, 10), low: new THREE.SphereGeometry(JOINT_RADIUS_M, 8, 5) },
      bone: { high: cylinder(12), low: cylinder(6) },
      markerDisc: discTexture(),
      glyph: new THREE.BoxGeometry(...GLYPH_SIZE_M),
      jointMaterial: new THREE.MeshStandardMaterial({ color: PALETTE.joint, roughness: 0.5 }),
      glyphMaterial: new THREE.MeshStandardMaterial({ color: PALETTE.glyph, roughness: 0.4, emissive: 0x332200 }),
    };
    this.resetView();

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
      this.lastNowMs = null;
      this.#applyTime(true);
    });
    this.canvas.addEventListener('pointermove', (e) => this.#hover(e));
    this.canvas.addEventListener('pointerleave', () => this.onHover?.(null));
    this.resize();
    this.renderer.setAnimationLoop((now) => this.#tick(now));
  }

  #t;
  #centre;
  #delta;
  #box;
  #pointer;
  #raycaster;
  #shared;

  /**
   * Rendering quality: 'high' (physically based floor, anisotropic grid, soft 2048²
   * shadows, the display's pixel ratio up to 2) or 'low' (coarser joint and bone
   * meshes, Lambert floor, plain
   * filtering, hard 1024² shadows, half the pixels in each direction) for software WebGL and slow
   * GPUs; 'auto' starts high and drops to low when 6 of the last 8 frame intervals of
   * playback were over 40 ms.
   */
  setQuality(level) {
    this.qualityMode = ['high', 'low', 'auto'].includes(level) ? level : 'auto';
    this.#setLevel(this.qualityMode === 'low' ? 'low' : 'high');
    this.autoFrom = this.frameCount;
  }

  #setLevel(level) {
    if (this.quality === level) return;
    this.quality = level;
    const low = level === 'low';
    this.ground.material = this.floorMaterials[level];
    this.ground.material.map.anisotropy = low ? 1 : 8;
    this.ground.material.map.needsUpdate = true;
    this.renderer.shadowMap.type = low ? THREE.BasicShadowMap : THREE.PCFShadowMap;
    const size = low ? 1024 : 2048;
    if (this.sun.shadow.mapSize.x !== size) {
      this.sun.shadow.mapSize.set(size, size);
      this.sun.shadow.map?.dispose();
      this.sun.shadow.map = null;
    }
    this.renderer.shadowMap.needsUpdate = true;
    for (const e of this.entries) {
      if (!e.skeleton) continue;
      e.skeleton.jointMesh.geometry = this.#shared.joint[level];
      e.skeleton.boneMesh.geometry = this.#shared.bone[level];
    }
    this.resize();
    this.container.dataset.quality = level;
  }

  /** One motion (the single-motion form of setMotions). @param {MotionInput} motion */
  setMotion(motion) {
    this.setMotions([motion]);
  }

  /**
   * Replaces the motions on stage.
   * @param {MotionInput[]} motions
   */
  setMotions(motions) {
    const built = motions.map((m, i) => buildEntry(m, i, this.#shared, this.quality));
    this.#clear();
    this.entries = built;
    for (const e of built) for (const mesh of e.meshes) this.scene.add(mesh);
    let start = Infinity;
    let end = -Infinity;
    for (const e of built) {
      for (const take of [e.skeleton, e.markers]) {
        if (!take) continue;
        start = Math.min(start, -take.syncFrame / take.rateHz);
        end = Math.max(end, (take.frames - 1 - take.syncFrame) / take.rateHz);
      }
    }
    this.startS = Number.isFinite(start) ? start : 0;
    this.endS = Number.isFinite(end) ? end : 0;
    this.timeS = this.startS;
    this.#applyLayout();
    this.#applyTime(true);
    this.resetView();
  }

  #clear() {
    for (const e of this.entries) {
      for (const mesh of e.meshes) {
        this.scene.remove(mesh);
        if (mesh.material !== this.#shared.jointMaterial && mesh.material !== this.#shared.glyphMaterial) mesh.material.dispose();
        if (mesh.isPoints) mesh.geometry.dispose(); // its own; the instanced meshes share theirs
        else mesh.dispose();
      }
    }
    this.entries = [];
  }

  /** The first motion's skeleton (joints count and frames), for tests and readouts. */
  get motion() {
    const s = this.entries[0]?.skeleton;
    return s ? { joints: s.joints, frames: s.frames, rateHz: s.rateHz, names: s.names } : null;
  }

  get durationS() {
    return this.endS - this.startS;
  }

  /** The finest frame step among the loaded takes, seconds. */
  get stepS() {
    let rate = 0;
    for (const e of this.entries) rate = Math.max(rate, e.skeleton?.rateHz ?? 0, e.markers?.rateHz ?? 0);
    return rate ? 1 / rate : 1 / 60;
  }

  setLayout(layout) {
    this.layout = layout === 'side' ? 'side' : 'overlay';
    this.#applyLayout();
    this.#applyTime(true);
    this.resetView();
  }

  #applyLayout() {
    const n = this.entries.length;
    this.entries.forEach((e, i) => e.offset.set(this.layout === 'side' ? (i - (n - 1) / 2) * SIDE_BY_SIDE_M : 0, 0, 0));
  }

  /** Sets a motion's colour (its bones, and the tint of its markers). */
  setColor(index, color) {
    const e = this.entries[index];
    if (!e) return;
    e.color = color;
    e.skeleton?.boneMesh.material.color.set(color);
    e.markers?.mesh.material.color.set(new THREE.Color(color).lerp(new THREE.Color(0xffffff), 0.55));
  }

  /** Moves the clock to `timeS` seconds (clamped to the loaded takes). */
  seek(timeS) {
    this.timeS = Math.min(Math.max(timeS, this.startS), this.endS);
    this.#applyTime(false);
  }

  /** Steps `n` frames of the take with the finest rate (negative: backwards), landing
   * exactly on a frame of that take. */
  step(n) {
    let take = null;
    for (const e of this.entries) for (const t of [e.skeleton, e.markers]) if (t && (!take || t.rateHz > take.rateHz)) take = t;
    if (!take) return;
    const f = frameAt(this.timeS, take.rateHz, take.syncFrame, take.frames) + n;
    this.seek((Math.min(Math.max(f, 0), take.frames - 1) - take.syncFrame) / take.rateHz);
  }

  /** Shows frame `f` of the first motion (wrapping), for callers that count frames. */
  setFrame(f) {
    const take = this.entries[0]?.skeleton ?? this.entries[0]?.markers;
    if (!take) return;
    const k = ((Math.round(f) % take.frames) + take.frames) % take.frames;
    this.seek((k - take.syncFrame) / take.rateHz);
  }

  #applyTime(force) {
    const t = this.#t;
    let changed = force;
    for (const e of this.entries) {
      const s = e.skeleton;
      if (s) {
        const f = frameAt(this.timeS, s.rateHz, s.syncFrame, s.frames);
        if (force || f !== s.frame) {
          s.frame = f;
          poseFrame(s.data, s.stride, f, s.parents, s.bones, e.offset, s.jointMesh.instanceMatrix.array, s.boneMesh.instanceMatrix.array, t);
          s.jointMesh.instanceMatrix.needsUpdate = true;
          s.boneMesh.instanceMatrix.needsUpdate = true;
          if (e.glyphs) {
            glyphFrame(s.data, s.stride, f, s.joints, e.glyphs.joints, e.offset, e.glyphs.mesh.instanceMatrix.array, t);
            e.glyphs.mesh.instanceMatrix.needsUpdate = true;
          }
          changed = true;
        }
      }
      const k = e.markers;
      if (k) {
        const f = frameAt(this.timeS, k.rateHz, k.syncFrame, k.frames);
        if (force || f !== k.frame) {
          k.frame = f;
          const points = k.mesh.geometry.attributes.position;
          markerFrame(k.positions, f, k.count, e.offset, points.array);
          points.needsUpdate = true;
          changed = true;
        }
      }
    }
    if (!changed) return;
    const first = this.entries[0];
    this.frame = first ? (first.skeleton ?? first.markers).frame : 0;
    this.#followRoots();
    this.onTime?.(this.timeS);
  }

  /** Mean root position (x, z) of the figures on stage, into #centre; false if none. */
  #rootCentre() {
    let n = 0;
    this.#centre.set(0, 0, 0);
    for (const e of this.entries) {
      const s = e.skeleton;
      if (s) {
        const k = s.frame * s.joints * s.stride;
        if (!Number.isFinite(s.data[k] + s.data[k + 2])) continue;
        this.#centre.x += s.data[k] + e.offset.x;
        this.#centre.z += s.data[k + 2] + e.offset.z;
        n++;
      } else if (e.markers) {
        const m = e.markers;
        const base = m.frame * m.count * 3;
        for (let i = 0; i < m.count; i++) {
          const x = m.positions[base + 3 * i];
          const z = m.positions[base + 3 * i + 2];
          if (!Number.isFinite(x + z)) continue;
          this.#centre.x += (x + e.offset.x) / m.count;
          this.#centre.z += (z + e.offset.z) / m.count;
        }
        n++;
      }
    }
    if (!n) return false;
    this.#centre.x /= n;
    this.#centre.z /= n;
    return true;
  }

  #followRoots() {
    if (!this.#rootCentre()) return;
    if (this.follow) {
      this.#delta.subVectors(this.#centre, this.controls.target).setY(0);
      this.controls.target.add(this.#delta);
      this.camera.position.add(this.#delta);
    }
    this.sun.position.set(this.#centre.x + 3, 7, this.#centre.z + 2);
    this.sun.target.position.copy(this.#centre);
  }

  #tick(nowMs) {
    if (this.contextLost) return;
    const startMs = performance.now();
    if (this.lastNowMs !== null) {
      this.frameMs[this.frameCount % FRAME_SAMPLES] = nowMs - this.lastNowMs;
      this.frameCount++;
    }
    const dtS = this.lastNowMs === null ? 0 : Math.min((nowMs - this.lastNowMs) / 1000, 0.25);
    this.lastNowMs = nowMs;
    if (this.entries.length && this.playing && this.endS > this.startS) {
      let t = this.timeS + dtS * this.speed;
      if (t > this.endS) {
        if (this.loop) t = this.startS + ((t - this.startS) % (this.endS - this.startS + this.stepS));
        else {
          t = this.endS;
          this.playing = false;
          this.onEnded?.();
        }
      }
      if (t > this.endS) t = this.endS;
      this.timeS = t;
      this.#applyTime(false);
    }
    // 'auto' quality: drop to low when 6 of the last 8 frame intervals of playback were
    // over 40 ms (a dropped frame or a load does not count; no allocation).
    if (this.qualityMode === 'auto' && this.quality === 'high' && this.playing && this.frameCount - this.autoFrom >= 8) {
      let slow = 0;
      for (let i = 1; i <= 8; i++) if (this.frameMs[(this.frameCount - i) % FRAME_SAMPLES] > 40) slow++;
      if (slow >= 6) this.#setLevel('low');
    }
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
    this.workMs[this.frameCount % FRAME_SAMPLES] = performance.now() - startMs;
  }

  /** requestAnimationFrame intervals since `sinceCount` (default: all kept) — p50, p95,
   * max, ms — and the main thread's share of each frame (`workP50`, `workP95`). */
  frameStats(sinceCount = 0) {
    return ringStats(this.frameMs, this.workMs, this.frameCount, sinceCount);
  }


  /**
   * Frames everything on stage: the whole of every take (sampled every few frames), or,
   * when following the roots, the current place with room for the largest pose.
   */
  resetView() {
    const all = this.#box.makeEmpty();
    const pose = new THREE.Box3();
    const v = this.#t.a;
    let reach = 0; // largest half-diagonal of a single frame's box
    const add = (x, y, z) => {
      if (!Number.isFinite(x + y + z)) return;
      v.set(x, y, z);
      all.expandByPoint(v);
      pose.expandByPoint(v);
    };
    for (const e of this.entries) {
      for (const take of [e.skeleton, e.markers]) {
        if (!take) continue;
        const count = take === e.skeleton ? take.joints : take.count;
        const stride = take === e.skeleton ? take.stride : 3;
        const data = take === e.skeleton ? take.data : take.positions;
        const every = Math.max(1, Math.floor(take.frames / 48));
        for (let f = 0; f < take.frames; f += every) {
          pose.makeEmpty();
          for (let j = 0; j < count; j++) {
            const k = (f * count + j) * stride;
            add(data[k] + e.offset.x, data[k + 1], data[k + 2] + e.offset.z);
          }
          if (!pose.isEmpty()) reach = Math.max(reach, pose.getSize(this.#delta).length() / 2);
        }
      }
    }
    if (all.isEmpty()) all.set(new THREE.Vector3(-0.4, 0, -0.4), new THREE.Vector3(0.4, 1.8, 0.4));
    all.expandByPoint(v.set(all.min.x, 0, all.min.z)); // keep the floor in view
    const centre = all.getCenter(new THREE.Vector3());
    const size = all.getSize(new THREE.Vector3());
    // Half the height and half the width to fit; the view looks along a diagonal, so
    // the width is the larger horizontal extent.
    let halfH = size.y / 2;
    let halfW = Math.max(size.x, size.z) / 2;
    if (this.follow && this.#rootCentre()) {
      // Around the figures now; room for the largest pose and the side-by-side row.
      const spread = this.layout === 'side' ? ((this.entries.length - 1) * SIDE_BY_SIDE_M) / 2 : 0;
      const r = Math.max(reach, 0.5);
      halfH = Math.max(r, 0.9);
      halfW = r * 0.7 + spread;
      centre.set(this.#centre.x, halfH, this.#centre.z);
    }
    halfH = Math.max(halfH, 0.9);
    halfW = Math.max(halfW, 0.6);
    const vTan = Math.tan(THREE.MathUtils.degToRad(this.camera.fov / 2));
    const hTan = vTan * this.camera.aspect;
    // Fit both extents with a margin, plus half the depth (the near side comes closer).
    const distance = Math.max(halfH / vTan, halfW / hTan) * 1.15 + halfW * 0.5;
    const dir = new THREE.Vector3(0.62, 0.32, 0.72).normalize();
    this.controls.target.copy(centre);
    this.camera.position.copy(centre).addScaledVector(dir, distance);
    this.camera.far = Math.max(120, distance * 4);
    this.camera.updateProjectionMatrix();
    this.controls.update();
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    const dpr = window.devicePixelRatio || 1;
    this.renderer.setPixelRatio(this.quality === 'low' ? Math.min(dpr, 1) * 0.5 : Math.min(dpr, 2));
    this.renderer.setSize(w, h, true);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  #hover(event) {
    if (!this.onHover) return;
    const targets = [];
    for (const e of this.entries) {
      if (e.markers) targets.push(e.markers.mesh);
      if (e.glyphs) targets.push(e.glyphs.mesh);
    }
    if (!targets.length) return;
    // The instances and points moved since the last look: the raycaster's first test is
    // against the bounding sphere, so it must be the current one. Points are hit within
    // a few pixels, whatever the zoom.
    for (const mesh of targets) (mesh.isPoints ? mesh.geometry : mesh).computeBoundingSphere();
    const pixelM = (2 * this.camera.position.distanceTo(this.controls.target) * Math.tan(THREE.MathUtils.degToRad(this.camera.fov / 2))) / Math.max(1, this.canvas.clientHeight);
    this.#raycaster.params.Points.threshold = 5 * pixelM;
    const r = this.canvas.getBoundingClientRect();
    this.#pointer.set(((event.clientX - r.left) / r.width) * 2 - 1, -((event.clientY - r.top) / r.height) * 2 + 1);
    this.#raycaster.setFromCamera(this.#pointer, this.camera);
    const hit = this.#raycaster.intersectObjects(targets, false)[0];
    const label = hit ? hit.object.userData.labels?.[hit.instanceId ?? hit.index] : null;
    this.onHover(label ?? null, event.clientX, event.clientY);
  }

  /** The view as a PNG (rendered now, so the drawing buffer holds the frame). */
  pngBlob() {
    this.renderer.render(this.scene, this.camera);
    return new Promise((resolve, reject) => this.canvas.toBlob((b) => (b ? resolve(b) : reject(new Error('the canvas gave no PNG'))), 'image/png'));
  }

  /** Renders once and counts pixels: how many differ from the background, and how many
   * carry the first motion's bone colour (for tests and a quick health check). With a
   * `region` ({x, y, width, height} in drawing-buffer pixels from the top left) only that
   * part counts; `keep: true` also returns the pixels. */
  pixelStats({ keep = false } = {}) {
    this.renderer.render(this.scene, this.camera);
    return countPixels(this.renderer, this.entries[0]?.skeleton?.boneMesh.material.color ?? null, keep);
  }

  dispose() {
    this.renderer.setAnimationLoop(null);
    this.resizeObserver.disconnect();
    this.#clear();
    for (const v of Object.values(this.#shared)) for (const x of v.dispose ? [v] : Object.values(v)) x.dispose();
    this.controls.dispose();
    this.renderer.dispose();
    this.canvas.remove();
  }
}
