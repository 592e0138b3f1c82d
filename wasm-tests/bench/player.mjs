// `npm run bench` (player part), under Node on the real-data image of the build: loading a
// motion for the player (`loadSkeletalTake` + `forwardKinematics`) against the baseline of
// reading the same take's frame blob (`loadFrames`), and the per-frame pose mapping of
// the viewer (web/src/viewer/pose.js) for three 31-joint skeletons against the baseline of
// copying the same number of floats.
import { performance } from 'node:perf_hooks';
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import initSqlJs from 'sql.js';
import * as THREE from 'three';
import { ROOT } from '../e2e/harness.mjs';
import { poseFrame, scratch } from '../../web/src/viewer/pose.js';

const image = join(ROOT, 'web/public/db/real.sqlite');
if (!existsSync(image)) {
  console.log('(no web/public/db/real.sqlite: run `bash scripts/build-db.sh` with the shared data first)');
  process.exit(0);
}
const fewimu = await import(join(ROOT, 'pkg/node.js'));
const SQL = await initSqlJs();
const db = new SQL.Database(new Uint8Array(readFileSync(image)));
const takes = db.exec("SELECT f.id, f.frame_count FROM amc_file f JOIN motion m ON m.id = f.motion_id WHERE m.source = 'HDM05' ORDER BY f.id LIMIT 20")[0].values;
const frames = takes.reduce((n, [, f]) => n + f, 0);
const time = (fn, runs = 3) => {
  let best = Infinity;
  for (let r = 0; r < runs; r++) {
    const t = performance.now();
    fn();
    best = Math.min(best, performance.now() - t);
  }
  return best;
};
const blobMs = time(() => takes.forEach(([id]) => fewimu.loadFrames(db, 'amc_file', id).free()));
let fk;
const loadMs = time(() =>
  takes.forEach(([id]) => {
    const m = fewimu.loadSkeletalTake(db, 'amc_file', id);
    fk = m.forwardKinematics();
    m.free();
  }),
);
console.log(`\nplayer load, ${takes.length} HDM05 takes (${frames} frames), Node ${process.version}`);
console.log(`  baseline loadFrames (blob)                   ${(blobMs / takes.length).toFixed(2).padStart(7)} ms/take   1.00`);
console.log(`  loadSkeletalTake + forwardKinematics         ${(loadMs / takes.length).toFixed(2).padStart(7)} ms/take   ${(loadMs / blobMs).toFixed(2)}`);

// Per-frame pose mapping of three 31-joint skeletons.
const m0 = fewimu.loadSkeletalTake(db, 'amc_file', takes[0][0]);
const parents = Int32Array.from(m0.parents);
const n = m0.frames;
fk = m0.forwardKinematics();
m0.free();
const bones = Int32Array.from([...parents.keys()].filter((j) => parents[j] >= 0));
const jointOut = new Float32Array(parents.length * 16);
const boneOut = new Float32Array(bones.length * 16);
const t = scratch();
const offset = new THREE.Vector3();
const rounds = 20;
const poseMs = time(() => {
  for (let r = 0; r < rounds; r++) for (let f = 0; f < n; f++) for (let k = 0; k < 3; k++) poseFrame(fk, 7, f, parents, bones, offset, jointOut, boneOut, t);
});
const sink = new Float32Array(jointOut.length + boneOut.length);
const copyMs = time(() => {
  for (let r = 0; r < rounds; r++)
    for (let f = 0; f < n; f++)
      for (let k = 0; k < 3; k++) {
        sink.set(fk.subarray(f * parents.length * 7, f * parents.length * 7 + jointOut.length));
        sink.set(fk.subarray(f * parents.length * 7, f * parents.length * 7 + boneOut.length), jointOut.length);
      }
});
const per = (ms) => ((ms / (rounds * n)) * 1e3).toFixed(2);
console.log(`viewer pose mapping, 3 skeletons × ${parents.length} joints per shown frame`);
console.log(`  baseline copy of the matrix floats           ${per(copyMs).padStart(7)} µs/frame  1.00`);
console.log(`  poseFrame × 3                                ${per(poseMs).padStart(7)} µs/frame  ${(poseMs / copyMs).toFixed(2)}`);
db.close();
