// The npm module's database side under Node: importFiles (the Rust mapping over sql.js)
// fills a database exactly as the native `fewimu import` does (rusqlite), table by table,
// and the saved queries bind and answer the same.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, readdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, relative, resolve } from 'node:path';
import initSqlJs from 'sql.js';
import { ROOT } from './harness.mjs';

const DATA = resolve(process.env.FEWIMU_DATA ?? join(ROOT, '../shared/data'));
const haveData = existsSync(join(DATA, 'cmu_asf_amc'));
if (!haveData && process.env.CI) throw new Error(`CI: the shared data is missing at ${DATA}`);

function walk(dir) {
  return readdirSync(dir, { withFileTypes: true }).flatMap((e) => (e.isDirectory() ? walk(join(dir, e.name)) : [join(dir, e.name)])).sort();
}

function cli() {
  const exe = join(process.env.CARGO_TARGET_DIR ?? join(ROOT, 'target'), 'release/fewimu');
  execFileSync('cargo', ['build', '--release', '--quiet', '-p', 'fewimu-cli'], { cwd: ROOT, stdio: 'inherit' }); // a no-op when fresh
  return exe;
}

test('importFiles in Node fills the tables exactly as the native importer', { skip: !haveData && 'no shared data (set FEWIMU_DATA)', timeout: 600_000 }, async () => {
  const fewimu = await import(join(ROOT, 'pkg/node.js'));
  const SQL = await initSqlJs();
  const folders = ['cmu_asf_amc/02', 'hdm05_asf_amc/paired_amc_c3d', 'opensim_trc/gait2354_subject01', 'voisard2023_ipol_gait_imu/GaitData'];
  const files = folders.flatMap((f) => walk(join(DATA, f))).filter((p) => !/voisard.*\/[2-9]|10-/.test(relative(DATA, p)));
  files.push(join(DATA, 'voisard2023_ipol_gait_imu/participants.csv'));
  const paths = files.map((p) => relative(DATA, p));
  const contents = files.map((p) => new Uint8Array(readFileSync(p)));

  const db = new SQL.Database();
  db.exec(fewimu.schemaSql());
  const t = performance.now();
  const summary = fewimu.importFiles(db, paths, contents, { timestamp: '2026-01-01T00:00:00Z' });
  const seconds = (performance.now() - t) / 1e3;
  assert.deepEqual(summary.errors, []);
  console.log(`# wasm + sql.js in Node: ${summary.total_rows} rows from ${summary.files} files in ${seconds.toFixed(2)} s (${Math.round(summary.total_rows / seconds)} rows/s)`);

  // The same files through the native CLI (paths relative to the data folder, like here).
  const out = join(mkdtempSync(join(tmpdir(), 'fewimu-import-')), 'native.sqlite');
  const native = JSON.parse(execFileSync(cli(), ['import', '--json', '--db', out, '--timestamp', '2026-01-01T00:00:00Z', ...paths], { cwd: DATA, encoding: 'utf8' }));
  assert.equal(native.files, summary.files);
  assert.deepEqual(summary.rows, native.rows);
  const other = new SQL.Database(readFileSync(out));
  const tables = db.exec("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name")[0].values.map((r) => r[0]);
  for (const t of tables) {
    const a = db.exec(`SELECT count(*) FROM ${t}`)[0].values[0][0];
    const b = other.exec(`SELECT count(*) FROM ${t}`)[0].values[0][0];
    assert.equal(a, b, t);
  }
  // Same numbers, not just counts: the AMC values and the physics rows.
  const sum = (d, sql) => d.exec(sql)[0].values[0].map((v) => (v === null ? null : Number(v.toPrecision(12))));
  for (const sql of [
    'SELECT sum(rx), sum(ry), sum(rz), sum(tx) FROM amc_data',
    'SELECT sum(com_y_m), sum(zmp_x_m), sum(ang_mom_y_kgm2ps) FROM physics_based_features',
    'SELECT sum(x), sum(z), count(residual) FROM c3d_data',
    'SELECT sum(sens_acc_x), sum(sens_ornt_w) FROM xsens_data',
  ]) assert.deepEqual(sum(db, sql), sum(other, sql), sql);
  // Demographics from participants.csv reached the actors.
  const v = db.exec("SELECT gender, height_cm, age_years FROM actors WHERE name = 'voisard-1'")[0].values[0];
  const row = readFileSync(join(DATA, 'voisard2023_ipol_gait_imu/participants.csv'), 'utf8').split('\n').find((l) => l.startsWith('1,')).split(',');
  assert.deepEqual(v, [row[2], Number(row[3]), Number(row[1])]);

  // Saved queries: bound through bindSavedQuery, same answer as the native CLI.
  for (const q of fewimu.savedQueries()) {
    const { sql, params } = fewimu.bindSavedQuery(q.name, {});
    const st = db.prepare(sql);
    st.bind(params);
    let n = 0;
    while (st.step()) n++;
    st.free();
    const nat = JSON.parse(execFileSync(cli(), ['query', out, '--saved', q.name, '--json'], { encoding: 'utf8' }));
    assert.equal(n, nat.row_count, q.name);
  }
  // The dissertation's queries as printed: the same answer as the native CLI.
  const printed = fewimu.dissertationQueries();
  assert.equal(printed.filter((q) => !q.id.startsWith('extra-')).length, 11);
  for (const q of printed) {
    const n = db.exec(q.sql)[0]?.values.length ?? 0;
    const nat = JSON.parse(execFileSync(cli(), ['query', out, '--sql', q.sql, '--json'], { encoding: 'utf8' }));
    assert.equal(n, nat.row_count, q.id);
  }
  assert.throws(() => fewimu.bindSavedQuery('all_actors', { nope: '1' }), /bindSavedQuery: .*no parameter 'nope'/);
  assert.throws(() => fewimu.importFiles(db, ['a'], [], {}), /importFiles: 1 paths but 0 file contents/);
  // Importing again adds nothing.
  const again = fewimu.importFiles(db, paths, contents, {});
  assert.equal(again.files, 0);
  assert.equal(again.total_rows, 0);
  db.close();
  other.close();
});

test('loadFrames and motionTensor read takes into Float32Arrays', { skip: !haveData && 'no shared data (set FEWIMU_DATA)' }, async () => {
  const fewimu = await import(join(ROOT, 'pkg/node.js'));
  const SQL = await initSqlJs();
  const rel = ['hdm05_asf_amc/asf/HDM_bd.asf', 'hdm05_asf_amc/amc/HDM_bd_hopBothLegs1hops_001_120.amc', 'hdm05_asf_amc/amc/HDM_bd_hopBothLegs1hops_002_120.amc', 'hdm05_asf_amc/amc/HDM_bd_squat1Reps_001_120.amc'];
  const db = new SQL.Database();
  db.exec(fewimu.schemaSql());
  const s = fewimu.importFiles(db, rel, rel.map((p) => new Uint8Array(readFileSync(join(DATA, p)))), {});
  assert.deepEqual(s.errors, []);
  const [id, frames] = db.exec("SELECT id, frame_count FROM amc_file WHERE path LIKE '%hops_001%'")[0].values[0];
  const blob = fewimu.loadFrames(db, 'amc_file', id);
  const rows = fewimu.loadFrames(db, 'amc_file', id, true);
  assert.equal(blob.frameCount, frames);
  assert.deepEqual(blob.channels, rows.channels);
  assert.ok(blob.data instanceof Float32Array);
  assert.equal(blob.data.length, frames * blob.channels.length);
  assert.deepEqual(Array.from(blob.data), Array.from(rows.data));
  // The first values are the AMC's first frame as written: root TX TY TZ RX RY RZ.
  const amc = readFileSync(join(DATA, rel[1]), 'utf8');
  const root = amc.split('\n').find((l) => l.startsWith('root ')).trim().split(/\s+/).slice(1).map(Number);
  root.forEach((v, i) => assert.ok(Math.abs(blob.data[i] - v) < 1e-4 * Math.max(1, Math.abs(v)), `root ${i}`));
  assert.throws(() => fewimu.loadFrames(db, 'nope_file', 1), /loadFrames: no frame data for table 'nope_file'/);
  assert.throws(() => fewimu.loadFrames(db, 'amc_file', 999), /loadFrames: amc_file 999 has no frame_blob/);

  const t = fewimu.motionTensor(db, { actors: ['bd'], classes: ['hop', 'workout'], repetitions: 2, frames: 30, source: 'HDM05' });
  const dofs = blob.channels.length;
  assert.deepEqual(t.shape, [1, 2, 2, 30, dofs]);
  assert.equal(t.data.length, 2 * 2 * 30 * dofs);
  assert.deepEqual(t.motions.map((m) => m !== null), [true, true, true, false], JSON.stringify(t.motions));
  assert.ok(t.motions[0] !== null && t.motions[1] !== null && t.motions[2] !== null && t.motions[3] === null);
  for (let c = 0; c < dofs; c++) assert.equal(t.data[c], blob.data[c]); // frame 0 of the first hop
  assert.ok(t.data.slice(3 * 30 * dofs).every(Number.isNaN), 'the missing second squat is NaN');
  assert.throws(() => fewimu.motionTensor(db, { actors: [] }), /motionTensor: spec.classes/);
  db.close();
});

test('loadSkeletalTake gives the motion of the file it was imported from', { skip: !haveData && 'no shared data (set FEWIMU_DATA)' }, async () => {
  const fewimu = await import(join(ROOT, 'pkg/node.js'));
  const SQL = await initSqlJs();
  const rel = ['hdm05_asf_amc/asf/HDM_bd.asf', 'hdm05_asf_amc/amc/HDM_bd_throwBasketball_001_120.amc', 'bvh_misc_bvhtoolbox/test_mocapbank.bvh'];
  const bytes = rel.map((p) => new Uint8Array(readFileSync(join(DATA, p))));
  const db = new SQL.Database();
  db.exec(fewimu.schemaSql());
  const s = fewimu.importFiles(db, rel, bytes, {});
  assert.deepEqual(s.errors, []);
  const close = (a, b, tol, what) => {
    assert.equal(a.length, b.length, `${what}: lengths`);
    let worst = 0;
    for (let i = 0; i < a.length; i++) worst = Math.max(worst, Math.abs(a[i] - b[i]));
    assert.ok(worst < tol, `${what}: differs by ${worst}`);
  };
  // AMC: against readAsfAmc of the same bytes (joint order may differ: compare by name).
  const [amcId] = db.exec('SELECT id FROM amc_file')[0].values[0];
  const stored = fewimu.loadSkeletalTake(db, 'amc_file', amcId);
  const file = fewimu.readAsfAmc(bytes[0], bytes[1], 120);
  assert.equal(stored.frames, file.frames);
  assert.equal(stored.rateHz, 120);
  const [ps, pf] = [stored.jointPositions(), file.jointPositions()];
  const [ns, nf] = [stored.names, file.names];
  const order = nf.map((n) => ns.indexOf(n));
  assert.ok(order.every((k) => k >= 0), 'same joint names');
  const picked = new Float32Array(pf.length);
  for (let f = 0; f < file.frames; f++) order.forEach((k, j) => picked.set(ps.subarray((f * ns.length + k) * 3, (f * ns.length + k) * 3 + 3), (f * nf.length + j) * 3));
  close(picked, pf, 5e-4, 'AMC joint positions');
  // BVH, and the BVH export reads back to the same positions.
  const [bvhId] = db.exec('SELECT id FROM bvh_file')[0].values[0];
  const bvh = fewimu.loadSkeletalTake(db, 'bvh_file', bvhId);
  close(bvh.jointPositions(), fewimu.readBvh(bytes[2]).jointPositions(), 5e-4, 'BVH joint positions');
  const text = fewimu.writeBvh(stored);
  assert.match(text, /^HIERARCHY\n/);
  close(fewimu.readBvh(new TextEncoder().encode(text)).jointPositions(), ps, 1e-3, 'AMC → BVH → positions');
  assert.throws(() => fewimu.loadSkeletalTake(db, 'amc_file', 999), /loadSkeletalTake: amc_file 999: no such take/);
  assert.throws(() => fewimu.loadSkeletalTake(db, 'c3d_file', 1), /loadSkeletalTake: no skeletal take in table 'c3d_file'/);
  assert.throws(() => fewimu.loadSkeletalTake(db, 'amc_file', 1.5), /loadSkeletalTake: fileId must be a whole number/);
  for (const m of [stored, file, bvh]) m.free();
  db.close();
});

test('an image of the previous schema is migrated in sql.js as natively', async () => {
  const fewimu = await import(join(ROOT, 'pkg/node.js'));
  const SQL = await initSqlJs();
  const fixture = join(ROOT, 'crates/motiondb/tests/fixtures/schema_v1.sqlite');
  const db = new SQL.Database(new Uint8Array(readFileSync(fixture)));
  assert.throws(() => db.exec('SELECT label FROM markers'), /no such column: label/);
  const done = fewimu.migrateDatabase(db);
  assert.ok(done.renamed.includes('markers.name → label'), JSON.stringify(done.renamed));
  assert.ok(done.renamed.length >= 30, `${done.renamed.length}`);
  assert.equal(done.blobs, 2);
  assert.match(done.summary, /columns renamed/);
  const [[label, x]] = db.exec("SELECT mk.label, d.x FROM c3d_data d JOIN markers mk ON mk.id = d.marker_id WHERE d.c3d_file_id = 900 AND d.frame = 1 AND mk.label = 'RFHD'")[0].values;
  assert.deepEqual([label, x], ['RFHD', 0.31]);
  assert.equal(db.exec('SELECT sync_frame FROM c3d_file WHERE id = 900')[0].values[0][0], 0.1);
  // The schema then applies on top, and a second migration has nothing to do.
  db.exec(fewimu.schemaSql());
  assert.deepEqual(fewimu.migrateDatabase(db).renamed, []);
  for (const q of fewimu.dissertationQueries()) db.exec(q.sql);
  db.close();
});
