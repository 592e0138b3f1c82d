// `npm run bench` (wasm part): the cases of cases.mjs in Node and in headless Chromium.
import { performance } from 'node:perf_hooks';
import { existsSync, mkdirSync, readdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import { ROOT, openSite } from '../e2e/harness.mjs';
import { runAll, runParse, format } from './cases.mjs';
import { runContacts } from './contacts.mjs';
import { runBiometrics } from './biometrics.mjs';
import { runReconstruction } from './reconstruction.mjs';
import { runSensorsDecode, runSensorsLatency, samplesOf, encodeTiled, realTimeChunks } from './sensors.mjs';
import { installFakeSerial } from '../e2e/fake-serial.mjs';

const DATA = resolve(process.env.FEWIMU_DATA ?? join(ROOT, '../shared/data'));
const FILES = {
  bvh: 'mann_dog_mocap_bvh/D1_001_KAN01_001.bvh',
  asf: 'hdm05_asf_amc/asf/HDM_bk.asf',
  amc: 'hdm05_asf_amc/amc/HDM_bk_lieDownFloor_005_120.amc',
  c3d: 'vicon_nexus_c3d_csv_pair/markers_analogs.c3d',
  trc: 'opensim_trc/gait2354_subject01/subject01_walk1.trc',
  awinda: 'voisard2023_ipol_gait_imu/GaitData/6-1_lb.txt',
  lowerBack: 'voisard2023_ipol_gait_imu/GaitData/1-1_lb.txt',
};
const haveData = Object.values(FILES).every((f) => existsSync(join(DATA, f)));
const files = haveData ? Object.fromEntries(Object.entries(FILES).map(([k, f]) => [k, new Uint8Array(readFileSync(join(DATA, f)))])) : null;
if (!haveData) console.log(`(no shared data at ${DATA}: the parse benchmarks are skipped; set FEWIMU_DATA)`);

const fewimu = await import(join(ROOT, 'pkg/node.js'));

/** The reconstruction case's inputs: a base of every HDM05 motion but the test motion
 * (built here, its bytes handed to the page) and the test motion's ASF/AMC. */
const RECON_TEST = 'HDM_bd_jogLeftCircle4StepsRstart_001_120';
function reconstructionFiles() {
  const dir = join(DATA, 'hdm05_asf_amc');
  if (!existsSync(join(dir, `amc/${RECON_TEST}.amc`))) return null;
  const b = new fewimu.KnowledgeBaseBuilder(false);
  for (const f of readdirSync(join(dir, 'amc')).filter((f) => f.endsWith('.amc')).sort()) {
    if (f === `${RECON_TEST}.amc`) continue;
    const m = fewimu.readAsfAmc(readFileSync(join(dir, `asf/HDM_${f.slice(4, 6)}.asf`)), readFileSync(join(dir, 'amc', f)), 120);
    b.add(m, f.replace(/\.amc$/, ''), f.slice(4, 6));
    m.free();
  }
  const kb = b.finish();
  const base = kb.toBytes();
  kb.free();
  b.free();
  return { base, asf: new Uint8Array(readFileSync(join(dir, 'asf/HDM_bd.asf'))), amc: new Uint8Array(readFileSync(join(dir, `amc/${RECON_TEST}.amc`))) };
}
const reconFiles = reconstructionFiles();

/** The real base: every Bandai Namco dataset-2 take (unpacked by scripts/lib.sh
 * `unpack_data` into target/data, or FEWIMU_DATA_UNPACKED) but the test take, built here
 * and written to target/bench/ for the page to fetch. */
const BANDAI_TEST = 'dataset-2_walk_elderly_001';
function bandaiFiles() {
  const dir = join(process.env.FEWIMU_DATA_UNPACKED ?? join(ROOT, 'target/data'), 'bandai_namco_bvh/dataset-2');
  if (!existsSync(join(dir, `${BANDAI_TEST}.bvh`))) return null;
  const t0 = performance.now();
  const b = new fewimu.KnowledgeBaseBuilder(false);
  for (const f of readdirSync(dir).filter((f) => f.endsWith('.bvh')).sort()) {
    if (f === `${BANDAI_TEST}.bvh`) continue;
    const m = fewimu.readBvh(readFileSync(join(dir, f)));
    b.add(m, f.replace(/\.bvh$/, ''));
    m.free();
  }
  const kb = b.finish();
  const buildMs = performance.now() - t0;
  const base = kb.toBytes();
  kb.free();
  b.free();
  mkdirSync(join(ROOT, 'target/bench'), { recursive: true });
  writeFileSync(join(ROOT, 'target/bench/bandai.fwkb'), base);
  const bvh = new Uint8Array(readFileSync(join(dir, `${BANDAI_TEST}.bvh`)));
  writeFileSync(join(ROOT, 'target/bench/bandai-test.bvh'), bvh);
  return { base, bvh, buildMs };
}
const bandai = bandaiFiles();
if (!bandai) console.log('(no unpacked Bandai Namco dataset-2 in target/data: the real-base reconstruction is skipped; scripts/lib.sh unpack_data)');
const bandaiTitle = (where, s) =>
  `full-body reconstruction on a REAL base, wasm in ${where}, one thread: Bandai Namco dataset-2, ${s.frames.toLocaleString('en')} real frames (no tiling; built in Node in ${(bandai.buildMs / 1000).toFixed(1)} s, ${(bandai.base.length / 1e6).toFixed(0)} MB), K = ${s.k}, M = 13, I = 64, setup E, GCCMR, ${s.testFrames} frames of ${BANDAI_TEST}`;
const reconTitle = (where, s) =>
  `full-body reconstruction, wasm in ${where}, one thread: HDM05 base tiled to ${s.frames.toLocaleString('en')} frames FOR TIMING ONLY (×${s.copies}), K = ${s.k}, M = 13, I = 64, setup E, GCCMR, ${s.testFrames} frames of ${RECON_TEST}`;
const nodeRows = runAll(fewimu, () => performance.now());
console.log(format(nodeRows, `wasm in Node ${process.version} (median of 15 runs)`));
if (files) console.log(format(runParse(fewimu, files, BVHLoader, () => performance.now()), `parsing, wasm in Node ${process.version} (median of 9 runs)`));
if (files) console.log(format(runContacts(fewimu, files.lowerBack, () => performance.now()), `ground contacts, wasm in Node ${process.version} (median of 5 runs)`));
if (files) console.log(format(runBiometrics(fewimu, files.lowerBack, () => performance.now()), `soft biometrics, wasm in Node ${process.version} (features: median of 9 runs; training: one run)`));
if (reconFiles) {
  const { rows, summary } = runReconstruction(fewimu, reconFiles, () => performance.now());
  console.log(format(rows, reconTitle(`Node ${process.version}`, summary)));
}
if (bandai) {
  const { rows, summary } = runReconstruction(fewimu, bandai, () => performance.now(), { tile: false });
  console.log(format(rows, bandaiTitle(`Node ${process.version}`, summary)));
}
const sensorsTitle = (where) => `live sensors: decode throughput, wasm in ${where} (median of 5 runs; ratio = wasm time / baseline time over the same bytes)`;
if (files) console.log(format(runSensorsDecode(fewimu, files.lowerBack, () => performance.now()), sensorsTitle(`Node ${process.version}`)));

writeFileSync(
  join(ROOT, 'wasm-tests/bench/index.html'),
  `<!doctype html><link rel="icon" href="data:,"><title>fewimu wasm benchmark</title><pre id="out">running…</pre>
<script type="importmap">{"imports": {"three": "../../node_modules/three/build/three.module.js"}}</script>
<script type="module">
import init, * as fewimu from '../../pkg/fewimu.js';
import { BVHLoader } from '../../node_modules/three/examples/jsm/loaders/BVHLoader.js';
import { runAll, runParse, format } from './cases.mjs';
import { runContacts } from './contacts.mjs';
import { runBiometrics } from './biometrics.mjs';
import { runReconstruction } from './reconstruction.mjs';
import { runSensorsDecode } from './sensors.mjs';
await init();
window.rows = runAll(fewimu, () => performance.now());
window.runParse = (files) => runParse(fewimu, files, BVHLoader, () => performance.now());
window.runContacts = (bytes) => runContacts(fewimu, bytes, () => performance.now());
window.runBiometrics = (bytes) => runBiometrics(fewimu, bytes, () => performance.now());
window.runReconstruction = (files) => runReconstruction(fewimu, files, () => performance.now());
window.runReconstructionFetched = async (baseUrl, bvhUrl) => {
  const get = async (u) => new Uint8Array(await (await fetch(u)).arrayBuffer());
  return runReconstruction(fewimu, { base: await get(baseUrl), bvh: await get(bvhUrl) }, () => performance.now(), { tile: false });
};
window.runSensorsDecode = (bytes) => runSensorsDecode(fewimu, bytes, () => performance.now());
document.getElementById('out').textContent = format(window.rows, 'wasm in this browser');
</script>`,
);
const site = await openSite({ dir: ROOT, requireIndex: false });
try {
  await site.page.goto(`${site.url}wasm-tests/bench/index.html`);
  await site.page.waitForFunction(() => window.rows, null, { timeout: 300_000 });
  const version = await site.browser.version();
  console.log(format(await site.page.evaluate(() => window.rows), `wasm in headless Chromium ${version} (median of 15 runs)`));
  if (files) {
    const b64 = Object.fromEntries(Object.entries(files).map(([k, v]) => [k, Buffer.from(v).toString('base64')]));
    const rows = await site.page.evaluate((encoded) => {
      const decoded = Object.fromEntries(Object.entries(encoded).map(([k, v]) => [k, Uint8Array.from(atob(v), (c) => c.charCodeAt(0))]));
      return window.runParse(decoded);
    }, b64);
    console.log(format(rows, `parsing, wasm in headless Chromium ${version} (median of 9 runs)`));
    const contacts = await site.page.evaluate((encoded) => window.runContacts(Uint8Array.from(atob(encoded), (c) => c.charCodeAt(0))), b64.lowerBack);
    console.log(format(contacts, `ground contacts, wasm in headless Chromium ${version} (median of 5 runs)`));
    const biometrics = await site.page.evaluate((encoded) => window.runBiometrics(Uint8Array.from(atob(encoded), (c) => c.charCodeAt(0))), b64.lowerBack);
    console.log(format(biometrics, `soft biometrics, wasm in headless Chromium ${version} (features: median of 9 runs; training: one run)`));
    const sensors = await site.page.evaluate((encoded) => window.runSensorsDecode(Uint8Array.from(atob(encoded), (c) => c.charCodeAt(0))), b64.lowerBack);
    console.log(format(sensors, sensorsTitle(`headless Chromium ${version}`)));
  }
  if (reconFiles) {
    const b64 = Object.fromEntries(Object.entries(reconFiles).map(([k, v]) => [k, Buffer.from(v).toString('base64')]));
    const { rows, summary } = await site.page.evaluate((encoded) => {
      const decoded = Object.fromEntries(Object.entries(encoded).map(([k, v]) => [k, Uint8Array.from(atob(v), (c) => c.charCodeAt(0))]));
      return window.runReconstruction(decoded);
    }, b64);
    console.log(format(rows, reconTitle(`headless Chromium ${version}`, summary)));
    console.log(`  (memory: the tiled base is ~${((summary.frames * 276) / 1e6).toFixed(0)} MB in the crate's compact storage; RMS of the timed run ${summary.rmsCm.toFixed(1)} cm)`);
  }
  if (bandai) {
    const { rows, summary } = await site.page.evaluate(() => window.runReconstructionFetched('../../target/bench/bandai.fwkb', '../../target/bench/bandai-test.bvh'));
    console.log(format(rows, bandaiTitle(`headless Chromium ${version}`, summary)));
    console.log(`  (RMS of the timed run ${summary.rmsCm.toFixed(1)} cm, DB1: the test take's style is in the base)`);
  }
} finally {
  await site.close();
}

// Live sensors end to end: three fake serial ports fed in real time → the built app's
// live worker → the pose on screen (needs web/dist: npm run build).
const trial = ['1-1_lb.txt', '1-1_lf.txt', '1-1_rf.txt'].map((f) => join(DATA, 'voisard2023_ipol_gait_imu/GaitData', f));
if (trial.every((f) => existsSync(f)) && existsSync(join(ROOT, 'web/dist/index.html'))) {
  const streams = trial.map((f) => {
    const s = samplesOf(fewimu, new Uint8Array(readFileSync(f)));
    return realTimeChunks(encodeTiled(fewimu, s, 'xbus', 1), (s.counter[s.n - 1] + 1) / s.rateHz);
  });
  const seconds = 30;
  const olng = await runSensorsLatency({ openSite, installFakeSerial, streams: streams.map((s) => s.slice()), seconds, method: 'olng' });
  const lat = await runSensorsLatency({ openSite, installFakeSerial, streams, seconds });
  console.log(`\nlive sensors end to end in headless Chromium ${lat.version}: 3 fake serial ports (Voisard 1-1 lower back, left and right foot, Xbus at 100 Hz) fed in real time for ${seconds} s,`);
  console.log(`  setup G [1 2 5], a base of 16 motions of the default image (mirrored); latency from the bytes' arrival to the pose on screen over the last ${lat.n} poses:`);
  console.log(`  GCCMR (each frame waits for its live contacts): median ${lat.median.toFixed(1)} ms, p95 ${lat.p95.toFixed(1)} ms; ${lat.frames} frames reconstructed`);
  console.log(`  OLNG (no contacts, the same run's baseline): median ${olng.median.toFixed(1)} ms, p95 ${olng.p95.toFixed(1)} ms (aim ≤ 100 ms); GCCMR / OLNG ${(lat.median / olng.median).toFixed(2)}× at the median`);
  console.log(`  of which bytes → pose message on the main thread (decode, frames, contacts, reconstruction, FK in the live worker): GCCMR median ${lat.receivedMedian.toFixed(1)} ms, p95 ${lat.receivedP95.toFixed(1)} ms; OLNG ${olng.receivedMedian.toFixed(1)} / ${olng.receivedP95.toFixed(1)} ms;`);
  console.log(`  the rest waits for the next animation frame: median frame interval ${lat.frameMs.toFixed(0)} ms at quality ${lat.quality} (WebGL on the CPU: SwiftShader)`);
  const lc = lat.contacts;
  console.log(`  ground contacts of the lower-back sensor (causal detector): final ${lc.latencyS?.toFixed(2)} s after the sample; ${lc.framesWith} of ${lc.frames} frames reconstructed with both feet's contacts known`);
} else {
  console.log('\n(live sensors end to end skipped: needs the Voisard trial 1-1 in FEWIMU_DATA and web/dist)');
}
console.log('\n  (the page is wasm-tests/bench/index.html: serve the repository root and open it in any browser)');
