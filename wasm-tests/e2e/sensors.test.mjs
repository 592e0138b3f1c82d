// End-to-end tests of the Sensors view (live IMUs over Web Serial) on the built site with
// the real-data image. Real serial ports cannot be used headless (requestPort never
// settles), so a SerialPort-like fake (fake-serial.mjs) is injected; its bytes are the
// project's encoder's (the wasm package, here in Node) on real Voisard et al. recordings
// (lower back and feet, Xsens MTw text), with garbage between frames, checksum-breaking
// bit flips, dropped packets and chunks cut at random byte positions (inside frames).
//
// Checked: a denied port and a closed chooser are shown; three sensors (the lower back
// over Xbus on one port, both feet over the line protocol on another) are recorded with a
// disconnect and a reconnection in the middle, and the recording in the database — and
// its CSV export — holds every sample of the source file that was sent, equal as f32,
// frame = packet counter (the source's gap rows and the injected drops are missing
// frames); the view's counts equal what was injected; the typed annotations are
// keywords of the motion; calibration works on the trials' still start and reports an
// error on walking; replay of a database recording at ×10 drives the reconstruction and
// shows a pose and the latency. Writes docs/screenshot-sensors.png.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync, copyFileSync, writeFileSync, mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { openSite, appReady, ROOT } from './harness.mjs';
import { installFakeSerial } from './fake-serial.mjs';

const DATA = resolve(process.env.FEWIMU_DATA ?? join(ROOT, '../shared/data'));
const TRIAL = join(DATA, 'voisard2023_ipol_gait_imu/GaitData');
const REAL = join(ROOT, 'web/dist/db/real.sqlite');
const HAVE = existsSync(join(TRIAL, '1-1_lb.txt')) && existsSync(REAL);
if (!HAVE && process.env.CI) throw new Error(`CI: the Voisard recordings (${TRIAL}) or the real-data image (${REAL}) are missing`);
const skip = !HAVE && `no Voisard recordings at ${TRIAL} or no ${REAL} (set FEWIMU_DATA and build with the shared data)`;

let site;
let fewimu;
const until = (page, fn, arg, timeout = 120_000) => page.waitForFunction(fn, arg, { timeout });

/** A seeded PRNG (mulberry32), so a failure can be replayed. */
function rng(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/** A Voisard file's samples as the reader gives them: rows with values (counter = row
 * index; the NaN rows are the packets the device lost). */
function source(file) {
  const rec = fewimu.readImu(readFileSync(join(TRIAL, file)));
  const ch = rec.channels.length;
  const data = rec.data;
  const rows = [];
  for (let s = 0; s < rec.samples; s++) if (Number.isFinite(data[s * ch])) rows.push({ counter: s, v: Array.from(data.subarray(s * ch, s * ch + 9)) });
  const gaps = rec.missingSamples;
  rec.free();
  return { file, rows, gaps, rateHz: 100 };
}

/** What the encoder does with `faults` (crates/sensors encode.rs, documented there): the
 * indices it does not deliver, frames corrupted, garbage runs. */
function injected(n, { garbageEvery = 0, corruptEvery = 0, dropEvery = 0 }) {
  const lost = new Set();
  let sent = 0;
  let corrupted = 0;
  let garbage = 0;
  let lastCorrupted = false;
  for (let i = 0; i < n; i++) {
    if (dropEvery && (i + 1) % dropEvery === 0) {
      lost.add(i);
      continue;
    }
    sent++;
    if (garbageEvery && sent > 1 && sent % garbageEvery === 0 && !lastCorrupted) garbage++;
    lastCorrupted = false;
    if (corruptEvery && sent % corruptEvery === 0) {
      corrupted++;
      lost.add(i);
      lastCorrupted = true;
    }
  }
  return { lost, corrupted, garbage, dropped: [...lost].length - corrupted };
}

/** A synthetic orientation for the Xbus stream (the Voisard text has none): a slow turn about z. */
const quatOf = (counter) => [Math.cos(counter * 0.005), 0, 0, Math.sin(counter * 0.005)].map(Math.fround);

/** Encodes rows of several sensors (interleaved by counter) into one stream, with
 * quaternions from `quatOf` when `withQuat`. */
function encode(protocol, ids, parts, faults, withQuat = false) {
  const all = [];
  parts.forEach((rows, k) => rows.forEach((r) => all.push({ k, ...r })));
  all.sort((a, b) => a.counter - b.counter || a.k - b.k);
  const n = all.length;
  const sensor = Uint16Array.from(all, (r) => r.k);
  const counter = Float64Array.from(all, (r) => r.counter);
  const timeS = Float64Array.from(all, (r) => r.counter / 100);
  const pick = (from, len) => Float32Array.from(all.flatMap((r) => r.v.slice(from, from + len)));
  const bytes = fewimu.encodeSensors(protocol, ids, 100, sensor, counter, timeS, pick(0, 3), pick(3, 3), pick(6, 3), withQuat ? Float32Array.from(all.flatMap((r) => quatOf(r.counter))) : new Float32Array(0), faults);
  const inj = injected(n, faults);
  const delivered = all.filter((_, i) => !inj.lost.has(i));
  return { bytes, all, delivered, inj };
}

/** Cuts bytes into chunks of 1–`max` bytes at random positions (inside frames too). */
function chunks(bytes, random, max = 300) {
  const out = [];
  for (let o = 0; o < bytes.length;) {
    const n = Math.min(bytes.length - o, 1 + Math.floor(random() * max));
    out.push(Buffer.from(bytes.subarray(o, o + n)).toString('base64'));
    o += n;
  }
  return out;
}

/** Dropped packets a decoder counts from the counters it saw, per sensor. */
function droppedOf(delivered, k) {
  const c = delivered.filter((r) => r.k === k).map((r) => r.counter);
  return c.length ? c[c.length - 1] - c[0] + 1 - c.length : 0;
}

before(async () => {
  if (!HAVE) return;
  fewimu = await import(join(ROOT, 'pkg/node.js'));
  site = await openSite({ viewport: { width: 1400, height: 1000 } });
  await site.context.addInitScript(installFakeSerial);
  await site.page.goto(`${site.url}#library`);
  assert.equal(await appReady(site.page), 'true');
  const { page } = site;
  if ((await page.inputValue('#db-select')) !== 'real.sqlite') {
    await page.selectOption('#db-select', 'real.sqlite');
    await until(page, () => /real\.sqlite/.test(document.querySelector('#db-info')?.textContent ?? ''), null, 120_000);
  }
  await page.click('a[data-section="sensors"]');
  await until(page, () => Number(document.querySelector('#sensors').dataset.sources) > 0);
});

after(async () => {
  await site?.close();
});

test('a closed chooser and a denied permission are shown plainly', { skip }, async () => {
  const { page } = site;
  await page.evaluate(() => window.__fakeSerial.deny('NotFoundError', 'No port selected by the user.'));
  await page.click('#ss-connect');
  await until(page, () => /No port was chosen/.test(document.querySelector('#ss-alert').textContent));
  await page.evaluate(() => window.__fakeSerial.deny('SecurityError', 'Access denied.'));
  await page.click('#ss-connect');
  await until(page, () => /Permission to use serial ports was denied \(SecurityError: Access denied\.\)/.test(document.querySelector('#ss-alert').textContent));
  assert.equal(await page.getAttribute('#ss-alert', 'role'), 'alert');
  await page.evaluate(() => document.querySelectorAll('#ss-alert .ss-dismiss').forEach((b) => b.click()));
});

/** Connects fake port `id` through the Connect button with `protocol`. */
async function connect(page, id, protocol) {
  await page.selectOption('#ss-protocol', protocol);
  await page.evaluate((i) => window.__fakeSerial.answer(i), id);
  await page.click('#ss-connect');
  await until(page, (i) => window.__fakeSerial.info(i).open, id);
}

test('three sensors recorded through garbage, corruption, drops, split frames and a reconnection: the database holds the source samples exactly', { skip }, async () => {
  const { page } = site;
  const lb = source('1-1_lb.txt');
  const lf = source('1-1_lf.txt');
  const rf = source('1-1_rf.txt');
  assert.ok(lb.gaps > 0 || lf.gaps > 0 || rf.gaps > 0, 'the trial has packets its device lost');
  // Port A: the lower back over Xbus, in two parts with a disconnect between them.
  const cut = Math.floor(lb.rows.length * 0.45);
  const xFaults = { seed: 7, garbageEvery: 53, garbageLen: 9, corruptEvery: 89, dropEvery: 127 };
  const a1 = encode('xbus', ['lb'], [lb.rows.slice(0, cut)], xFaults, true);
  const a2 = encode('xbus', ['lb'], [lb.rows.slice(cut)], { ...xFaults, seed: 8 }, true);
  // Port B: both feet over the line protocol (one port, two sensor ids), with checksums.
  const lFaults = { seed: 9, garbageEvery: 61, garbageLen: 12, corruptEvery: 101, dropEvery: 149, checksum: true };
  const b = encode('line', ['lf', 'rf'], [lf.rows, rf.rows], lFaults);
  const random = rng(2026);
  const chunksA1 = chunks(a1.bytes, random);
  const chunksA2 = chunks(a2.bytes, random);
  const chunksB = chunks(b.bytes, random);
  console.log(`# port A (Xbus): ${a1.bytes.length + a2.bytes.length} bytes in ${chunksA1.length + chunksA2.length} chunks; port B (line): ${b.bytes.length} bytes in ${chunksB.length} chunks`);

  const ids = await page.evaluate(() => [window.__fakeSerial.add({ usbVendorId: 0x2639, usbProductId: 0x0301 }), window.__fakeSerial.add({ usbVendorId: 0x1a86, usbProductId: 0x7523 })]);
  await connect(page, ids[0], 'xbus');
  assert.equal((await page.evaluate((i) => window.__fakeSerial.info(i), ids[0])).baudRate, 921600, 'Xbus opens at 921 600 bd by default');
  await connect(page, ids[1], 'line');
  assert.equal((await page.evaluate((i) => window.__fakeSerial.info(i), ids[1])).baudRate, 115200);

  // Record, with a name and typed annotations.
  await page.fill('#ss-rec-name', 'voisard 1-1 over serial');
  await page.fill('#ss-rec-notes', 'walking, outdoor');
  await page.click('#ss-record');
  await until(page, () => document.querySelector('#sensors').dataset.recording);
  const motionId = Number(await page.evaluate(() => document.querySelector('#sensors').dataset.recording));

  await page.evaluate(([i, c]) => window.__fakeSerial.push(i, c), [ids[0], chunksA1]);
  await page.evaluate(([i, c]) => window.__fakeSerial.push(i, c), [ids[1], chunksB]);
  const playB = page.evaluate((i) => window.__fakeSerial.play(i, { intervalMs: 4, perTick: 2 }), ids[1]);
  assert.equal(await page.evaluate((i) => window.__fakeSerial.play(i, { intervalMs: 4, perTick: 2 }), ids[0]), true);
  // Assign the sites: the Xbus device names itself by bus id only.
  await until(page, () => document.querySelectorAll('.ss-sensor').length === 3);
  const key = await page.$$eval('.ss-sensor', (els) => els.map((e) => e.querySelector('.ss-id').textContent));
  assert.deepEqual(key.slice().sort(), ['bus-FF', 'lf', 'rf'].sort(), `sensors: ${key}`);
  await page.selectOption('.ss-port[data-conn] .ss-sensor:has(.ss-id:text-is("bus-FF")) .ss-site', 'trunk');
  assert.equal(await page.inputValue('.ss-sensor:has(.ss-id:text-is("lf")) .ss-site'), 'lankle');
  assert.equal(await page.inputValue('.ss-sensor:has(.ss-id:text-is("rf")) .ss-site'), 'rankle');

  // Disconnect port A mid-stream: shown plainly; the recording goes on.
  await until(page, (n) => Number(document.querySelectorAll('.ss-port')[0]?.dataset.samples ?? 0) >= n, a1.delivered.length, 60_000).catch(async (err) => {
    console.log(JSON.stringify(await page.evaluate(() => ({ ports: window.fewimu.sections.sensors.ports, sensors: window.fewimu.sections.sensors.sensors, alerts: document.querySelector('#ss-alert').textContent }))));
    throw err;
  });
  await page.evaluate((i) => window.__fakeSerial.disconnect(i), ids[0]);
  await until(page, () => /disconnected \(The device has been lost\.\)\. The recording goes on/.test(document.querySelector('#ss-alert').textContent));
  assert.equal(await page.evaluate(() => document.querySelectorAll('.ss-port')[0].dataset.state), 'lost');
  // The device comes back: the same connection reopens and the rest of the stream follows.
  await page.evaluate(([i, c]) => window.__fakeSerial.push(i, c), [ids[0], chunksA2]);
  await page.evaluate((i) => window.__fakeSerial.reconnect(i), ids[0]);
  await until(page, (i) => window.__fakeSerial.info(i).open, ids[0]);
  assert.equal(await page.evaluate((i) => window.__fakeSerial.info(i).opens, ids[0]), 2);
  assert.equal(await page.evaluate((i) => window.__fakeSerial.play(i, { intervalMs: 4, perTick: 2 }), ids[0]), true);
  assert.equal(await playB, true);

  // Every delivered sample arrives; then stop.
  const want = a1.delivered.length + a2.delivered.length + b.delivered.length;
  await until(page, (n) => window.fewimu.sections.sensors.recording?.samples >= n, want, 60_000);
  await page.waitForTimeout(300);
  await page.click('#ss-record');
  await until(page, () => document.querySelector('#sensors').dataset.recorded);
  assert.equal(Number(await page.evaluate(() => document.querySelector('#sensors').dataset.recorded)), motionId);

  // The counts shown are what was injected.
  const ports = await page.$$eval('.ss-port', (els) => els.map((e) => ({ ...e.dataset })));
  const [pa, pb] = ports;
  assert.equal(Number(pa.sessions), 2);
  assert.equal(Number(pa.samples), a1.delivered.length + a2.delivered.length);
  assert.equal(Number(pa.checksumErrors), a1.inj.corrupted + a2.inj.corrupted, 'Xbus checksum errors');
  assert.equal(Number(pa.droppedPackets), droppedOf(a1.delivered, 0) + droppedOf(a2.delivered, 0), 'Xbus dropped packets (the device’s gaps + the injected drops + the corrupted frames)');
  assert.equal(Number(pa.resyncs), a1.inj.garbage + a1.inj.corrupted + a2.inj.garbage + a2.inj.corrupted, 'Xbus resyncs (one per garbage run, one per corrupted frame)');
  assert.equal(Number(pb.samples), b.delivered.length);
  assert.equal(Number(pb.checksumErrors), b.inj.corrupted, 'line checksum errors');
  assert.equal(Number(pb.droppedPackets), droppedOf(b.delivered, 0) + droppedOf(b.delivered, 1), 'line dropped packets');
  console.log(`# injected: Xbus ${a1.inj.corrupted + a2.inj.corrupted} corrupted, ${a1.inj.dropped + a2.inj.dropped} dropped, ${a1.inj.garbage + a2.inj.garbage} garbage runs; line ${b.inj.corrupted} / ${b.inj.dropped} / ${b.inj.garbage}; shown ${JSON.stringify({ a: { c: pa.checksumErrors, d: pa.droppedPackets, r: pa.resyncs }, b: { c: pb.checksumErrors, d: pb.droppedPackets, r: pb.resyncs, m: pb.malformed } })}`);

  // The database: every delivered sample, equal as f32, frame = counter − the first one.
  const q = await page.evaluate((id) => window.fewimu.bridge.call('sql', {
    sql: `SELECT j.name, d.frame, d.acc_x_mps2, d.acc_y_mps2, d.acc_z_mps2, d.gyr_x_rads, d.gyr_y_rads, d.gyr_z_rads, d.mag_x_ut, d.mag_y_ut, d.mag_z_ut
            FROM imu_file f JOIN imu_data d ON d.imu_file_id = f.id LEFT JOIN joints j ON j.id = d.joint_id WHERE f.motion_id = ? ORDER BY f.id, d.frame`,
    params: [id],
  }), motionId);
  const stored = q.statements[0].rows;
  const diag = await page.evaluate((id) => window.fewimu.bridge.call('sql', { sql: `SELECT f.id, f.path, f.frame_count, count(d.frame), min(d.frame), max(d.frame), group_concat(DISTINCT coalesce(d.joint_id, 'null')) FROM imu_file f LEFT JOIN imu_data d ON d.imu_file_id = f.id WHERE f.motion_id = ? GROUP BY f.id`, params: [id] }), motionId);
  console.log(`# stored files: ${JSON.stringify(diag.statements[0].rows)}`);
  const expected = {
    lowerback: [...a1.delivered, ...a2.delivered],
    lfoot: b.delivered.filter((r) => r.k === 0),
    rfoot: b.delivered.filter((r) => r.k === 1),
  };
  for (const [joint, rows] of Object.entries(expected)) {
    const got = stored.filter((r) => r[0] === joint);
    assert.equal(got.length, rows.length, `${joint}: ${got.length} rows stored, ${rows.length} delivered`);
    const c0 = rows[0].counter;
    rows.forEach((r, i) => {
      const g = got[i];
      assert.equal(g[1], r.counter - c0, `${joint} row ${i}: frame`);
      for (let k = 0; k < 9; k++) assert.equal(Math.fround(g[2 + k]), Math.fround(r.v[k]), `${joint} counter ${r.counter} channel ${k}`);
    });
  }
  // The Xbus quaternions are in imu_orientation, one per sample, exactly; the line sensors sent none.
  const oq = await page.evaluate((id) => window.fewimu.bridge.call('sql', {
    sql: 'SELECT o.frame, o.quat_w, o.quat_x, o.quat_y, o.quat_z FROM imu_file f JOIN imu_orientation o ON o.imu_file_id = f.id WHERE f.motion_id = ? ORDER BY f.id, o.frame',
    params: [id],
  }), motionId);
  const orientations = oq.statements[0].rows;
  assert.equal(orientations.length, expected.lowerback.length, 'a quaternion per Xbus sample, none for the line sensors');
  expected.lowerback.forEach((r, i) => {
    assert.equal(orientations[i][0], r.counter - expected.lowerback[0].counter);
    const q = quatOf(r.counter);
    for (let k = 0; k < 4; k++) assert.equal(Math.fround(orientations[i][1 + k]), q[k], `quaternion of counter ${r.counter}`);
  });

  // Every missing frame is a gap of the source, an injected drop or a corrupted frame.
  const lbAll = new Set(lb.rows.map((r) => r.counter));
  const lbGot = new Set(expected.lowerback.map((r) => r.counter));
  const lbMissing = [...lbAll].filter((c) => !lbGot.has(c)).length;
  assert.equal(lbMissing, a1.inj.lost.size + a2.inj.lost.size);

  // The typed annotations are keywords of the motion, over the whole recording.
  const ann = await page.evaluate((id) => window.fewimu.bridge.call('sql', {
    sql: 'SELECT k.keyword, a.startframe, a.endframe FROM annotations a JOIN keywords k ON k.id = a.keyword_id WHERE a.motion_id = ? ORDER BY k.keyword',
    params: [id],
  }), motionId);
  assert.deepEqual(ann.statements[0].rows.map((r) => r[0]), ['outdoor', 'walking']);
  assert.ok(ann.statements[0].rows.every((r) => r[1] === 0 && r[2] > 2000));
  const meta = await page.evaluate((id) => window.fewimu.bridge.call('sql', { sql: 'SELECT source, file_type, name FROM motion WHERE id = ?', params: [id] }), motionId);
  assert.deepEqual(meta.statements[0].rows[0], ['recorded', 'imu', 'voisard 1-1 over serial']);

  // The CSV export: one row per sample with the counter and the same values.
  await page.selectOption('#ss-export-source', String(motionId));
  await page.click('#ss-export');
  await until(page, () => window.fewimu.sections.sensors.lastCsv);
  const csv = await page.evaluate(() => window.fewimu.sections.sensors.lastCsv);
  const lines = csv.text.trim().split('\n');
  assert.equal(lines[0], 'sensor,site,counter,time_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_rads,gyr_y_rads,gyr_z_rads,mag_x,mag_y,mag_z,quat_w,quat_x,quat_y,quat_z');
  assert.equal(lines.length - 1, want);
  const bySite = { trunk: expected.lowerback, lankle: expected.lfoot, rankle: expected.rfoot };
  const seen = { trunk: 0, lankle: 0, rankle: 0 };
  for (const line of lines.slice(1)) {
    const f = line.split(',');
    const rows = bySite[f[1]];
    assert.ok(rows, line);
    const r = rows[seen[f[1]]++];
    assert.equal(Number(f[2]), r.counter, line);
    for (let k = 0; k < 9; k++) assert.equal(Math.fround(Number(f[4 + k])), Math.fround(r.v[k]), line);
    const q = f[1] === 'trunk' ? quatOf(r.counter).map(String) : ['', '', '', ''];
    for (let k = 0; k < 4; k++) assert.equal(f[13 + k] === '' ? '' : String(Math.fround(Number(f[13 + k]))), q[k], line);
  }
  console.log(`# stored and exported ${want} samples of 3 sensors exactly (motion ${motionId})`);
});

test('calibration: the trial’s still start gives gravity and bias; walking is refused with the cause', { skip }, async () => {
  const { page } = site;
  const lb = source('2-1_lb.txt');
  // Only this sensor: the ports of the last test go.
  await page.evaluate(() => document.querySelectorAll('.ss-port .ss-disconnect').forEach((b) => b.click()));
  await until(page, () => !document.querySelector('.ss-port[data-state="open"]'));
  await page.evaluate(() => document.querySelectorAll('.ss-port .ss-remove').forEach((b) => b.click()));
  const id = await page.evaluate(() => window.__fakeSerial.add({ usbVendorId: 0x2639, usbProductId: 0x0302 }));
  await connect(page, id, 'xbus');
  const feed = async (rows) => {
    const e = encode('xbus', ['lb'], [rows], {});
    await page.evaluate(([i, c]) => window.__fakeSerial.push(i, c), [id, chunks(e.bytes, rng(1), 200)]);
    return page.evaluate((i) => window.__fakeSerial.play(i, { intervalMs: 2, perTick: 4 }), id);
  };
  await feed(lb.rows.slice(0, 20));
  await until(page, () => document.querySelectorAll('.ss-port[data-state="open"] .ss-sensor').length >= 1);
  await page.selectOption('.ss-port[data-state="open"] .ss-site', 'trunk');
  // The output rate: the configuration messages go to the port as the encoder writes them.
  await page.selectOption('.ss-port[data-state="open"] .ss-xbus-rate', '100');
  await until(page, (i) => window.__fakeSerial.info(i).written.length > 0, id);
  const written = (await page.evaluate((i) => window.__fakeSerial.info(i).written, id)).flat();
  assert.deepEqual(written, Array.from(fewimu.xbusConfigure(100)));
  await page.click('#ss-calibrate');
  await feed(lb.rows.slice(20, 300));
  await until(page, () => document.querySelector('#sensors').dataset.calibration === 'done');
  const ok = await page.$$eval('#ss-calib .ss-calib-card', (c) => c.map((x) => ({ ok: x.dataset.ok, text: x.textContent })));
  assert.equal(ok.length, 1, JSON.stringify(ok));
  assert.equal(ok[0].ok, 'true', ok[0].text);
  assert.match(ok[0].text, /gravity \(-?\d\.\d{3}, -?\d\.\d{3}, -?\d\.\d{3}\) · gyro bias/);
  console.log(`# calibration on the still start: ${ok[0].text}`);
  // Walking: refused, with the cause.
  await page.click('#ss-calibrate');
  await feed(lb.rows.slice(1200, 1500));
  await until(page, () => document.querySelector('#sensors').dataset.calibration === 'done');
  const bad = await page.$$eval('#ss-calib .ss-calib-card', (c) => c.map((x) => ({ ok: x.dataset.ok, text: x.textContent })));
  assert.equal(bad[0].ok, 'false', bad[0].text);
  assert.match(bad[0].text, /moved during calibration/);
  console.log(`# calibration while walking: ${bad[0].text}`);
  await page.evaluate((i) => window.__fakeSerial.disconnect(i), id);
  await until(page, () => !document.querySelector('.ss-port[data-state="open"]'));
  await page.evaluate(() => document.querySelectorAll('.ss-port .ss-remove').forEach((b) => b.click()));
  await page.evaluate(() => document.querySelectorAll('#ss-alert .ss-dismiss').forEach((b) => b.click()));
});

test('replay of a database recording at ×10 drives the reconstruction: a pose and the latency', { skip }, async () => {
  const { page } = site;
  // A small base of HDM05 motions for the live reconstruction.
  const built = await page.evaluate(() => window.fewimu.bridge.call('reconstructionBuild', { query: "SELECT id FROM motion WHERE source = 'HDM05' AND (name LIKE '%walk%' OR name LIKE '%jog%') ORDER BY name LIMIT 24", name: 'sensors test', mirror: true }));
  console.log(`# base: ${built.takes} takes, ${built.frames} frames in ${(built.buildMs / 1000).toFixed(1)} s`);
  await page.evaluate(() => window.fewimu.sections.sensors.reloadBases('sensors test'));
  await until(page, () => document.querySelector('#ss-base').value === 'sensors test');
  // The Voisard trial 1-1 as imported (three sensors with their joints).
  const option = await page.$$eval('#ss-replay-source option', (o) => o.map((x) => [x.value, x.textContent]).find(([, t]) => /^1-1 \(Voisard2023, 3 sensors/.test(t)));
  assert.ok(option, 'the imported Voisard trial 1-1 is offered');
  await page.selectOption('#ss-replay-source', option[0]);
  await page.selectOption('#ss-replay-protocol', 'xbus');
  await page.selectOption('#ss-replay-speed', '10');
  const before = await page.evaluate(() => window.fewimu.sections.sensors.totalFrames);
  await page.click('#ss-replay');
  await until(page, () => document.querySelector('#sensors').dataset.replay && window.fewimu.sections.sensors.sensors.length === 3);
  const sites = await page.evaluate(() => window.fewimu.sections.sensors.sensors.map((s) => s.site).sort());
  assert.deepEqual(sites, ['lankle', 'rankle', 'trunk']);
  // ×10: the 29 s trial plays in about 3 s; every 25 Hz frame is reconstructed.
  await until(page, () => document.querySelector('#sensors').dataset.replay === 'done', null, 120_000);
  // The live worker may still be busy with the last bytes (×10 is 250 frames/s).
  await until(page, (n) => window.fewimu.sections.sensors.totalFrames - n >= 25 * 28, before, 60_000).catch(() => {});
  // A loaded machine may deliver the last frames in one burst: the latency cards are
  // refreshed four times a second, after the pose of those frames is on screen.
  await until(page, () => Number(document.querySelector('#sensors').dataset.latencyCount) >= 1, null, 10_000).catch(() => {});
  const fast = await page.evaluate((n) => ({ data: { ...document.querySelector('#sensors').dataset }, frames: window.fewimu.sections.sensors.totalFrames - n, note: document.querySelector('#ss-pose-note').textContent }), before);
  assert.equal(fast.data.pose, 'true', JSON.stringify(fast));
  assert.ok(fast.frames >= 25 * 28, `frames reconstructed at ×10: ${fast.frames}`);
  assert.ok(Number(fast.data.latencyCount) >= 1 && Number.isFinite(Number(fast.data.latencyMedian)), JSON.stringify(fast.data));
  assert.ok(Number(fast.data.steps) > 20, `steps detected live: ${fast.data.steps}`);
  console.log(`# replay ×10: ${fast.frames} frames reconstructed, ${fast.data.steps} steps; latency median ${Number(fast.data.latencyMedian).toFixed(0)} ms over ${fast.data.latencyCount} poses drawn`);
  const cards = await page.$$eval('#ss-latency .an-card', (c) => c.map((x) => x.dataset.key));
  assert.deepEqual(cards.slice(0, 3), ['latency-last', 'latency-median', 'latency-p95']);

  // A biometrics model trained on the database's lower-back recordings.
  await page.click('#ss-model');
  await until(page, () => /model trained on|no biometrics model/.test(document.querySelector('#ss-bio').textContent), null, 300_000);
  const model = await page.textContent('#ss-bio');
  console.log(`# biometrics: ${model}`);
  // The live model is the gait method's (gravity-aligned step features).
  if (/model trained on/.test(model)) assert.match(model, /features gait-step/);
  assert.match(model, /model trained on [\d,]+ steps of \d+ subjects/);

  // ×1, as live: calibrated on the trial's still start, the biometrics estimate, the
  // screenshot, and the latency of real-time input.
  await page.selectOption('#ss-replay-speed', '1');
  await page.click('#ss-replay');
  await until(page, () => document.querySelector('#sensors').dataset.replay === 'running' && document.querySelectorAll('.ss-port[data-state="open"] .ss-sensor').length === 3);
  await page.click('#ss-calibrate');
  await until(page, () => document.querySelector('#sensors').dataset.calibration === 'done', null, 30_000);
  const cal = await page.$$eval('#ss-calib .ss-calib-card', (c) => c.map((x) => ({ ok: x.dataset.ok, text: x.textContent })));
  assert.equal(cal.length, 3);
  for (const c of cal) assert.equal(c.ok, 'true', c.text);
  assert.ok(cal.every((c) => /aligned to the .* segment of the base/.test(c.text)), JSON.stringify(cal));
  await until(page, () => document.querySelector('#sensors').dataset.biometrics === 'true', null, 60_000);
  const bio = await page.$$eval('#ss-bio .an-card', (c) => c.map((x) => `${x.dataset.key}: ${x.querySelector('.an-card-value').textContent}`));
  assert.equal(bio.length, 3);
  console.log(`# live biometrics: ${bio.join(', ')}`);
  await until(page, () => Number(document.querySelector('#sensors').dataset.latencyCount) > 60, null, 60_000).catch(async (err) => {
    console.log(JSON.stringify(await page.evaluate(() => ({ data: { ...document.querySelector('#sensors').dataset }, info: document.querySelector('#ss-analysis-info').textContent, setup: document.querySelector('#ss-setup').textContent, note: document.querySelector('#ss-pose-note').textContent, alerts: document.querySelector('#ss-alert').textContent, sensors: window.fewimu.sections.sensors.sensors }))));
    throw err;
  });
  await page.waitForTimeout(6000);
  const shot = await site.screenshot('sensors-replay');
  copyFileSync(shot, join(ROOT, 'docs/screenshot-sensors.png'));
  const lat = await page.evaluate(() => ({ median: Number(document.querySelector('#sensors').dataset.latencyMedian), p95: Number(document.querySelector('#sensors').dataset.latencyP95), n: Number(document.querySelector('#sensors').dataset.latencyCount), frames: window.fewimu.sections.sensors.frames, work: document.querySelector('#ss-latency [data-key="frames"] .hint')?.textContent, quality: window.fewimu.sections.sensors.viewer.quality }));
  console.log(`# replay ×1: latency bytes → pose on screen median ${lat.median.toFixed(0)} ms, p95 ${lat.p95.toFixed(0)} ms over ${lat.n} poses drawn (${lat.work}; quality ${lat.quality})`);
  assert.ok(lat.median > 0 && lat.median < 1000, JSON.stringify(lat));
  // The live contacts: final within the stated latency of the trunk's newest sample, and
  // GCCMR reconstructs its frames with them (held until they are final).
  const lc = await page.evaluate(() => ({ ...window.fewimu.sections.sensors.liveContacts, info: document.querySelector('#ss-analysis-info').textContent }));
  console.log(`# live contacts: final after ${lc.latencyS?.toFixed(2)} s, at most ${lc.lagMaxS?.toFixed(2)} s behind the trunk's newest sample; ${lc.framesWith} of ${lc.frames} frames reconstructed with both feet's contacts`);
  assert.ok(lc.latencyS > 0 && lc.latencyS <= 0.25, JSON.stringify(lc));
  assert.ok(lc.lagMaxS > 0 && lc.lagMaxS <= 0.5, JSON.stringify(lc));
  assert.ok(lc.frames > 100 && lc.framesWith > 0.5 * lc.frames && lc.framesWith <= lc.frames, JSON.stringify(lc));
  assert.match(lc.info, /final after 0\.2 s/);
  await page.click('#ss-replay-stop');
  assert.deepEqual(site.errors, []);
});

test('replay of files: an IMU text file and a capture of line-protocol bytes, as fast as possible', { skip }, async () => {
  const { page } = site;
  await page.evaluate(() => document.querySelectorAll('.ss-port .ss-disconnect').forEach((b) => b.click()));
  const dir = mkdtempSync(join(tmpdir(), 'fewimu-sensors-'));
  const rf = source('3-1_rf.txt');
  const cap = encode('line', ['rf'], [rf.rows], { seed: 3, garbageEvery: 40, garbageLen: 5 });
  const capture = join(dir, 'capture-3-1_rf.bin');
  writeFileSync(capture, cap.bytes);
  await page.setInputFiles('#ss-replay-file', [join(TRIAL, '3-1_lb.txt'), capture]);
  await page.selectOption('#ss-replay-speed', 'Infinity');
  await page.click('#ss-replay');
  await until(page, () => document.querySelector('#sensors').dataset.replay === 'done', null, 60_000);
  await page.waitForTimeout(500);
  const lb = source('3-1_lb.txt');
  const sensors = await page.evaluate(() => window.fewimu.sections.sensors.sensors.map((s) => ({ id: s.id, site: s.site, samples: s.samples, dropped: s.dropped })));
  const ports = await page.evaluate(() => window.fewimu.sections.sensors.ports.map((p) => ({ label: p.label, stats: p.stats })));
  const fromText = sensors.find((s) => s.id === 'bus-FF');
  const fromCapture = sensors.find((s) => s.id === 'rf');
  assert.equal(fromText.samples, lb.rows.length, JSON.stringify(sensors));
  assert.equal(fromText.site, 'trunk');
  assert.equal(fromText.dropped, lb.gaps, 'the file’s gap rows are dropped packets');
  assert.equal(fromCapture.samples, cap.delivered.length);
  assert.equal(fromCapture.site, 'rankle');
  const capPort = ports.find((p) => /capture/.test(p.label));
  assert.equal(capPort.stats.resyncs, cap.inj.garbage, JSON.stringify(capPort));
  console.log(`# file replay: ${JSON.stringify(sensors)}`);
  // The file input is cleared so that the database recording is replayed next time.
  await page.setInputFiles('#ss-replay-file', []);
  await page.evaluate(() => document.querySelectorAll('.ss-port .ss-remove').forEach((b) => b.click()));
  assert.deepEqual(site.errors, []);
});
