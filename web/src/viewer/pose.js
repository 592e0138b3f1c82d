// The typed-array → three.js mapping of one frame, kept apart from the renderer so it can
// be checked in Node: joint and bone instance matrices written straight into the
// InstancedMesh buffers (column-major 4 × 4, as three.js stores them). Nothing here
// allocates; the caller passes the scratch objects.
import * as THREE from 'three';

const Y_AXIS = new THREE.Vector3(0, 1, 0);

/** Scratch objects for the functions below (one set per viewer). */
export function scratch() {
  return { a: new THREE.Vector3(), b: new THREE.Vector3(), dir: new THREE.Vector3(), q: new THREE.Quaternion(), s: new THREE.Vector3(), m: new THREE.Matrix4(), zero: new THREE.Matrix4().makeScale(0, 0, 0) };
}

/**
 * Instance matrices of one frame of a skeleton.
 *
 * `fk` holds `frames × joints × stride` values: position (m, y up) and, when `stride` is
 * 7, the global orientation quaternion `x, y, z, w` (the Rust forward kinematics'
 * layout); `offset` shifts the whole figure (side-by-side layout). Joint `j` gets a
 * translation to its position in `jointOut[16 j ..]`; bone `i` (from `parents[bones[i]]`
 * to `bones[i]`) gets the matrix that maps the unit cylinder (base at the origin, tip at
 * (0, 1, 0)) onto the segment between the two joints in `boneOut[16 i ..]`. A joint
 * whose coordinates are not numbers is hidden (zero scale), and so are its bones.
 *
 * @param {Float32Array} fk
 * @param {number} stride 3 or 7
 * @param {number} frame
 * @param {Int32Array} parents
 * @param {Int32Array} bones joints with a parent
 * @param {THREE.Vector3} offset
 * @param {Float32Array} jointOut joints × 16
 * @param {Float32Array} boneOut bones × 16
 * @param {ReturnType<typeof scratch>} t
 */
export function poseFrame(fk, stride, frame, parents, bones, offset, jointOut, boneOut, t) {
  const joints = parents.length;
  const base = frame * joints * stride;
  t.s.set(1, 1, 1);
  t.q.identity();
  for (let j = 0; j < joints; j++) {
    const k = base + j * stride;
    t.a.set(fk[k] + offset.x, fk[k + 1] + offset.y, fk[k + 2] + offset.z);
    if (Number.isFinite(t.a.x + t.a.y + t.a.z)) t.m.compose(t.a, t.q, t.s).toArray(jointOut, 16 * j);
    else t.zero.toArray(jointOut, 16 * j);
  }
  for (let i = 0; i < bones.length; i++) {
    const j = bones[i];
    const p = base + parents[j] * stride;
    const c = base + j * stride;
    t.a.set(fk[p] + offset.x, fk[p + 1] + offset.y, fk[p + 2] + offset.z);
    t.b.set(fk[c] + offset.x, fk[c + 1] + offset.y, fk[c + 2] + offset.z);
    t.dir.subVectors(t.b, t.a);
    const length = t.dir.length();
    if (!Number.isFinite(length)) {
      t.zero.toArray(boneOut, 16 * i);
      continue;
    }
    if (length > 1e-9) t.dir.divideScalar(length);
    else t.dir.copy(Y_AXIS);
    t.q.setFromUnitVectors(Y_AXIS, t.dir);
    t.s.set(1, Math.max(length, 1e-6), 1);
    t.m.compose(t.a, t.q, t.s).toArray(boneOut, 16 * i);
  }
}

/**
 * Instance matrices of sensor glyphs: glyph `i` sits at joint `joints[i]` with the
 * joint's global orientation (needs `stride` 7), in `out[16 i ..]`.
 * @param {Float32Array} fk
 * @param {number} stride
 * @param {number} frame
 * @param {number} jointCount
 * @param {Int32Array} joints
 * @param {THREE.Vector3} offset
 * @param {Float32Array} out
 * @param {ReturnType<typeof scratch>} t
 */
export function glyphFrame(fk, stride, frame, jointCount, joints, offset, out, t) {
  const base = frame * jointCount * stride;
  t.s.set(1, 1, 1);
  for (let i = 0; i < joints.length; i++) {
    const k = base + joints[i] * stride;
    t.a.set(fk[k] + offset.x, fk[k + 1] + offset.y, fk[k + 2] + offset.z);
    if (stride === 7) t.q.set(fk[k + 3], fk[k + 4], fk[k + 5], fk[k + 6]);
    else t.q.identity();
    t.m.compose(t.a, t.q, t.s).toArray(out, 16 * i);
  }
}

/** Where a marker with a gap goes: far below the floor, outside every view. */
export const HIDDEN_Y_M = -1e6;

/**
 * Point positions of one frame of markers (`frames × markers × 3`, y up) into `out`
 * (`markers × 3`, a Points geometry's position buffer): a marker with a gap (NaN) is
 * moved to HIDDEN_Y_M, never drawn at the origin.
 */
export function markerFrame(positions, frame, markers, offset, out) {
  const base = frame * markers * 3;
  for (let i = 0; i < markers; i++) {
    const k = base + 3 * i;
    const x = positions[k];
    const y = positions[k + 1];
    const z = positions[k + 2];
    if (Number.isFinite(x + y + z)) {
      out[3 * i] = x + offset.x;
      out[3 * i + 1] = y + offset.y;
      out[3 * i + 2] = z + offset.z;
    } else {
      out[3 * i] = 0;
      out[3 * i + 1] = HIDDEN_Y_M;
      out[3 * i + 2] = 0;
    }
  }
}

/**
 * The frame of a take at clock time `timeS` (seconds from the common start): the take's
 * `syncFrame` is the frame at time 0, so takes of different rates stay time-aligned;
 * clamped to the take (a shorter take holds its last frame).
 */
export function frameAt(timeS, rateHz, syncFrame, frames) {
  const f = Math.floor(timeS * rateHz + 1e-6) + syncFrame;
  return f < 0 ? 0 : f >= frames ? frames - 1 : f;
}
