// The viewer's parts: the shared geometries and textures, the lights and floor, one
// motion's instanced meshes from its flat arrays (checked), and what the tests read (the
// pixel count, the render loop's frame statistics).
import * as THREE from 'three';

export const PALETTE = {
  background: 0x16202c,
  groundTruth: 0xe0453a,
  reconstruction: 0x3a7be0,
  baseline: 0x3aa655,
  joint: 0xf2f2f2,
  glyph: 0xff9f1a,
};

/** Colours for motions beyond the comparison preset (distinct, readable on the floor). */
export const DISTINCT = [0xe0453a, 0x3a7be0, 0x3aa655, 0xd98e04, 0x9b59d0, 0x17a2b8, 0xe83e8c, 0x8c6d46];
/** The dissertation figures' comparison palette: ground truth, reconstruction, baseline. */
export const COMPARISON = [PALETTE.groundTruth, PALETTE.reconstruction, PALETTE.baseline];

const BONE_RADIUS_M = 0.022;
export const JOINT_RADIUS_M = 0.032;
/** Markers are drawn as round points of a fixed size on screen (readable at any zoom). */
const MARKER_SIZE_PX = 7;
export const GLYPH_SIZE_M = [0.09, 0.06, 0.035];
export const GROUND_SIZE_M = 200;
export const SIDE_BY_SIDE_M = 1.4;
export const FRAME_SAMPLES = 2048;

/** A `size` × `size` canvas drawn by `draw(ctx, size)`, as an sRGB texture. */
function canvasTexture(size, draw) {
  const canvas = document.createElement('canvas');
  canvas.width = canvas.height = size;
  draw(canvas.getContext('2d'), size);
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  return texture;
}

/** One 1 m × 1 m grid cell, repeated over the floor. */
export function gridTexture() {
  const texture = canvasTexture(128, (ctx, size) => {
    ctx.fillStyle = '#1b2633';
    ctx.fillRect(0, 0, size, size);
    ctx.fillStyle = '#3a4a5c';
    ctx.fillRect(0, 0, size, 2);
    ctx.fillRect(0, 0, 2, size);
  });
  texture.wrapS = texture.wrapT = THREE.RepeatWrapping;
  texture.anisotropy = 8;
  return texture;
}

/** A bone: unit length along +y, base at the parent joint. */
export function cylinder(segments) {
  return new THREE.CylinderGeometry(BONE_RADIUS_M, BONE_RADIUS_M, 1, segments, 1, segments < 8).translate(0, 0.5, 0);
}

/** A round point sprite (white disc; the material colours it). */
export function discTexture() {
  return canvasTexture(32, (ctx, size) => {
    ctx.fillStyle = '#fff';
    ctx.beginPath();
    ctx.arc(size / 2, size / 2, size / 2 - 1, 0, 2 * Math.PI);
    ctx.fill();
  });
}

export function instanced(geometry, material, count) {
  const mesh = new THREE.InstancedMesh(geometry, material, Math.max(count, 1));
  mesh.count = count;
  mesh.castShadow = true;
  mesh.frustumCulled = false;
  mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
  return mesh;
}

/**
 * @typedef {{
 *   name?: string, color?: number,
 *   parents?: Int32Array, names?: string[], fk?: Float32Array, positions?: Float32Array,
 *   frames?: number, rateHz?: number, syncFrame?: number,
 *   markers?: {labels: string[], positions: Float32Array, frames: number, rateHz: number, syncFrame?: number},
 *   imus?: {joint: string, label: string}[],
 * }} MotionInput
 */

/**
 * Checks one motion's arrays and builds its meshes (nothing is added to a scene):
 * `shared` the viewer's shared geometries and materials, `quality` 'high' or 'low'.
 */
export function buildEntry(m, index, shared, quality) {
  const name = m.name ?? `motion ${index + 1}`;
  const fail = (what) => {
    throw new Error(`viewer: ${name}: ${what}`);
  };
  const color = m.color ?? DISTINCT[index % DISTINCT.length];
  const entry = { name, color, index, meshes: [], offset: new THREE.Vector3(), skeleton: null, markers: null, glyphs: null };
  const data = m.fk ?? m.positions;
  if (data) {
    const joints = m.parents?.length ?? 0;
    const stride = m.fk ? 7 : 3;
    if (!joints) fail('a skeleton needs parent indices');
    if (!(m.frames > 0) || !(m.rateHz > 0)) fail(`frames (${m.frames}) and rateHz (${m.rateHz}) must be > 0`);
    if (data.length !== m.frames * joints * stride) fail(`${data.length} values do not make ${m.frames} frames of ${joints} joints × ${stride}`);
    const bones = [];
    for (let j = 0; j < joints; j++) {
      const p = m.parents[j];
      if (p >= j) fail(`joint ${j} has parent ${p}: parents must come before their children`);
      if (p >= 0) bones.push(j);
    }
    const boneMesh = instanced(shared.bone[quality], new THREE.MeshStandardMaterial({ color, roughness: 0.45 }), bones.length);
    const jointMesh = instanced(shared.joint[quality], shared.jointMaterial, joints);
    entry.skeleton = { data, stride, joints, parents: Int32Array.from(m.parents), names: m.names ?? [], bones: Int32Array.from(bones), frames: m.frames, rateHz: m.rateHz, syncFrame: m.syncFrame ?? 0, jointMesh, boneMesh, frame: -1 };
    entry.meshes.push(boneMesh, jointMesh);
    const placed = (m.imus ?? []).map((s) => ({ ...s, j: entry.skeleton.names.indexOf(s.joint) })).filter((s) => s.j >= 0);
    if (placed.length) {
      const glyphMesh = instanced(shared.glyph, shared.glyphMaterial, placed.length);
      entry.glyphs = { joints: Int32Array.from(placed.map((s) => s.j)), labels: placed.map((s) => `${s.label} (on ${s.joint})`), mesh: glyphMesh };
      glyphMesh.userData.labels = entry.glyphs.labels;
      entry.meshes.push(glyphMesh);
    }
  }
  if (m.markers) {
    const k = m.markers;
    const count = k.labels.length;
    if (!(k.frames > 0) || !(k.rateHz > 0)) fail(`markers: frames (${k.frames}) and rateHz (${k.rateHz}) must be > 0`);
    if (k.positions.length !== k.frames * count * 3) fail(`markers: ${k.positions.length} values do not make ${k.frames} frames of ${count} markers × 3`);
    const tint = new THREE.Color(color).lerp(new THREE.Color(0xffffff), 0.55);
    const geometry = new THREE.BufferGeometry();
    const points = new THREE.BufferAttribute(new Float32Array(count * 3), 3).setUsage(THREE.DynamicDrawUsage);
    geometry.setAttribute('position', points);
    const mesh = new THREE.Points(geometry, new THREE.PointsMaterial({ color: tint, size: MARKER_SIZE_PX, sizeAttenuation: false, map: shared.markerDisc, alphaTest: 0.5 }));
    mesh.frustumCulled = false;
    mesh.userData.labels = k.labels;
    entry.markers = { positions: k.positions, labels: k.labels, count, frames: k.frames, rateHz: k.rateHz, syncFrame: k.syncFrame ?? 0, mesh, frame: -1 };
    entry.meshes.push(mesh);
  }
  if (!entry.skeleton && !entry.markers) fail('neither a skeleton nor markers');
  return entry;
}

/** Counts the pixels `renderer` has just drawn: how many differ from the background, and
 * how many carry the hue of `firstBone` (a THREE.Color, or null); `keep: true` also
 * returns them. */
export function countPixels(renderer, firstBone, keep) {
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth;
  const h = gl.drawingBufferHeight;
  const px = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  // Compare in sRGB bytes, as the canvas stores them (THREE.Color holds linear values).
  const bgHex = PALETTE.background;
  const [br, bgG, bb] = [(bgHex >> 16) & 255, (bgHex >> 8) & 255, bgHex & 255];
  const first = firstBone;
  const bone = (first ?? new THREE.Color(PALETTE.groundTruth)).getRGB(new THREE.Color(), THREE.SRGBColorSpace);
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
  return { width: w, height: h, nonBackground, boneLike, pixels: keep ? px : undefined };
}

/** The lights (a sky and a shadow-casting sun) and the floor, added to `scene`. */
export function buildStage(scene) {
  scene.add(new THREE.HemisphereLight(0xdfe8f5, 0x2a3340, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 2.2);
  sun.position.set(3, 6, 2);
  sun.castShadow = true;
  sun.shadow.mapSize.set(2048, 2048);
  sun.shadow.bias = -0.0004;
  sun.shadow.normalBias = 0.01;
  Object.assign(sun.shadow.camera, { left: -4, right: 4, top: 4, bottom: -4, near: 0.5, far: 24 });
  scene.add(sun, sun.target);
  // The floor: a 1 m grid drawn into a texture on a shadow-receiving plane (long
  // GL_LINES crossing behind the camera are dropped by some rasterisers).
  const map = gridTexture();
  map.repeat.set(GROUND_SIZE_M, GROUND_SIZE_M);
  const floorMaterials = {
    high: new THREE.MeshStandardMaterial({ map, roughness: 1, metalness: 0 }),
    low: new THREE.MeshLambertMaterial({ map }),
  };
  const ground = new THREE.Mesh(new THREE.PlaneGeometry(GROUND_SIZE_M, GROUND_SIZE_M), floorMaterials.high);
  ground.rotation.x = -Math.PI / 2;
  ground.receiveShadow = true;
  scene.add(ground);
  return { sun, ground, floorMaterials };
}

/** p50, p95 and max of the last `frameCount − sinceCount` (at most FRAME_SAMPLES) frame
 * intervals of the ring `frameMs`, and p50, p95 of the main thread's work `workMs`. */
export function ringStats(frameMs, workMs, frameCount, sinceCount) {
  const n = Math.min(frameCount - sinceCount, FRAME_SAMPLES, frameCount);
  if (n <= 0) return { frames: 0, p50: NaN, p95: NaN, max: NaN, workP50: NaN, workP95: NaN };
  const pick = (ring) => {
    const samples = new Float64Array(n);
    for (let i = 0; i < n; i++) samples[i] = ring[(frameCount - n + i) % FRAME_SAMPLES];
    return samples.sort();
  };
  const q = (samples, p) => samples[Math.min(n - 1, Math.floor(p * n))];
  const frame = pick(frameMs);
  const work = pick(workMs);
  return { frames: n, p50: q(frame, 0.5), p95: q(frame, 0.95), max: frame[n - 1], workP50: q(work, 0.5), workP95: q(work, 0.95) };
}
