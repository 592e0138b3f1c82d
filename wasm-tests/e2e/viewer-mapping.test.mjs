// The viewer's typed-array → three.js mapping (web/src/viewer/pose.js) on a two-bone
// skeleton with known angles, fed by the Rust forward kinematics of the npm module: the
// instance matrices put joints, bones and sensor glyphs where the hand computation says,
// in every frame; gaps hide; takes of different rates stay time-aligned.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import * as THREE from 'three';
import { ROOT } from './harness.mjs';
import { HIDDEN_Y_M, frameAt, glyphFrame, markerFrame, poseFrame, scratch } from '../../web/src/viewer/pose.js';

const s45 = Math.SQRT1_2;
const near = (a, b, what) => assert.ok(a.distanceTo(b) < 1e-5, `${what}: (${a.toArray().map((v) => v.toFixed(5))}) is not (${b.toArray()})`);

test('joint, bone and glyph matrices of a two-bone skeleton match the hand computation', async () => {
  const fewimu = await import(join(ROOT, 'pkg/node.js'));
  // root → upper (1 m up) → lower (1 m up). Frame 0: root at (1, 0, 0) turned 90° about z,
  // upper turned 90° about x. Frame 1: the same root, upper not turned.
  const translations = new Float32Array([1, 0, 0, 0, 1, 0, 0, 1, 0, 1, 0, 0, 0, 1, 0, 0, 1, 0]);
  const rotations = new Float32Array([0, 0, s45, s45, s45, 0, 0, s45, 0, 0, 0, 1, 0, 0, s45, s45, 0, 0, 0, 1, 0, 0, 0, 1]);
  const motion = new fewimu.Motion(['root', 'upper', 'lower'], new Int32Array([-1, 0, 1]), new Float32Array([0, 0, 0, 0, 1, 0, 0, 1, 0]), 100, translations, rotations);
  const fk = motion.forwardKinematics();
  motion.free();
  assert.equal(fk.length, 2 * 3 * 7);
  const expected = [
    [new THREE.Vector3(1, 0, 0), new THREE.Vector3(0, 0, 0), new THREE.Vector3(0, 0, 1)],
    [new THREE.Vector3(1, 0, 0), new THREE.Vector3(0, 0, 0), new THREE.Vector3(-1, 0, 0)],
  ];
  const parents = new Int32Array([-1, 0, 1]);
  const bones = new Int32Array([1, 2]);
  const offset = new THREE.Vector3(0.5, 0, -2);
  const t = scratch();
  const jointOut = new Float32Array(3 * 16);
  const boneOut = new Float32Array(2 * 16);
  const glyphOut = new Float32Array(16);
  const m = new THREE.Matrix4();
  const v = new THREE.Vector3();
  for (const frame of [0, 1]) {
    poseFrame(fk, 7, frame, parents, bones, offset, jointOut, boneOut, t);
    const at = (j) => expected[frame][j].clone().add(offset);
    for (let j = 0; j < 3; j++) near(v.set(0, 0, 0).applyMatrix4(m.fromArray(jointOut, 16 * j)), at(j), `frame ${frame} joint ${j}`);
    for (let i = 0; i < 2; i++) {
      const j = bones[i];
      m.fromArray(boneOut, 16 * i);
      near(v.set(0, 0, 0).applyMatrix4(m), at(parents[j]), `frame ${frame} bone ${i} base`);
      near(v.set(0, 1, 0).applyMatrix4(m), at(j), `frame ${frame} bone ${i} tip`);
      // The cylinder keeps its radius: the radial axes are not scaled.
      const e = m.elements;
      assert.ok(Math.abs(Math.hypot(e[0], e[1], e[2]) - 1) < 1e-6 && Math.abs(Math.hypot(e[8], e[9], e[10]) - 1) < 1e-6, `frame ${frame} bone ${i} radius`);
    }
    // The glyph on `lower` carries the global orientation Rz(90°) · Rx(90°) (frame 0) or
    // Rz(90°) (frame 1): its local x and y axes land where those rotations send them.
    glyphFrame(fk, 7, frame, 3, new Int32Array([2]), offset, glyphOut, t);
    m.fromArray(glyphOut, 0);
    near(v.set(0, 0, 0).applyMatrix4(m), at(2), `frame ${frame} glyph position`);
    const axisX = v.set(1, 0, 0).applyMatrix4(m).sub(at(2)).clone();
    const axisY = new THREE.Vector3(0, 1, 0).applyMatrix4(m).sub(at(2));
    near(axisX, new THREE.Vector3(0, 1, 0), `frame ${frame} glyph x axis`);
    near(axisY, frame === 0 ? new THREE.Vector3(0, 0, 1) : new THREE.Vector3(-1, 0, 0), `frame ${frame} glyph y axis`);
  }
  // Positions only (stride 3) give the same joints and bones.
  const positions = new Float32Array(2 * 3 * 3);
  for (let k = 0; k < 6; k++) positions.set(fk.subarray(7 * k, 7 * k + 3), 3 * k);
  const j3 = new Float32Array(3 * 16);
  const b3 = new Float32Array(2 * 16);
  poseFrame(positions, 3, 1, parents, bones, offset, j3, b3, t);
  poseFrame(fk, 7, 1, parents, bones, offset, jointOut, boneOut, t);
  assert.deepEqual(Array.from(j3), Array.from(jointOut));
  assert.deepEqual(Array.from(b3), Array.from(boneOut));
});

test('a joint or marker with a gap is hidden, not drawn at the origin', () => {
  const t = scratch();
  const fk = new Float32Array([0, 1, 0, 0, 0, 0, 1, NaN, NaN, NaN, 0, 0, 0, 1]);
  const jointOut = new Float32Array(2 * 16);
  const boneOut = new Float32Array(16);
  poseFrame(fk, 7, 0, new Int32Array([-1, 0]), new Int32Array([1]), new THREE.Vector3(), jointOut, boneOut, t);
  assert.equal(jointOut[16 + 15], 1, 'a zero-scale matrix is still affine');
  assert.deepEqual(Array.from(jointOut.subarray(16, 16 + 12)), new Array(12).fill(0), 'the joint with a gap has zero scale');
  assert.deepEqual(Array.from(boneOut.subarray(0, 12)), new Array(12).fill(0), 'so has its bone');
  const out = new Float32Array(2 * 3);
  markerFrame(new Float32Array([9, 9, 9, 9, 9, 9, 0.1, 0.2, 0.3, NaN, NaN, NaN]), 1, 2, new THREE.Vector3(1, 0, 0), out);
  assert.deepEqual(Array.from(out.subarray(0, 3)), [1.1, 0.2, 0.3].map(Math.fround), 'frame 1, shifted by the offset');
  assert.deepEqual(Array.from(out.subarray(3, 6)), [0, HIDDEN_Y_M, 0], 'the marker with a gap is out of sight');
});

test('takes of different rates and sync frames stay time-aligned on one clock', () => {
  // 120 Hz AMC and 60 Hz markers, the markers' frame 10 at time 0.
  for (const timeS of [0, 0.1, 0.5, 1.25]) {
    const a = frameAt(timeS, 120, 0, 1000);
    const b = frameAt(timeS, 60, 10, 1000);
    assert.ok(Math.abs(a / 120 - (b - 10) / 60) < 1 / 60, `t = ${timeS}: ${a} vs ${b}`);
  }
  assert.equal(frameAt(0.5, 120, 0, 1000), 60);
  assert.equal(frameAt(-1, 120, 0, 1000), 0, 'before the take: its first frame');
  assert.equal(frameAt(99, 120, 0, 1000), 999, 'after it: its last frame');
});
