// The live worker: its own fewimu wasm instance, so decoding and live analysis never queue
// behind the compute worker (which can be busy for seconds building a knowledge base).
//
// Bytes from each serial port arrive as transferred buffers stamped with the main
// thread's performance.now() at arrival. Each port (connection) has one SensorDecoder;
// every decoded sample goes straight back to the page (which plots it and keeps it for
// the recording) — nothing is held back or dropped here. The analysis runs on the
// sensors the page assigned to sites: calibrations applied, 25 Hz frames assembled on
// the sensors' own clocks (FrameAssembler), ground contacts from the lower-trunk sensor
// (ContactStream: the causal detector, each frame's states final 0.23 s after it; a
// 25 Hz frame waits for its contacts — GCCMR with the live contacts — at most 0.5 s past
// that, then goes as 0 = unreliable), the Reconstruction of a stored knowledge base, and
// the biometrics estimate of the trunk's last seconds once enough steps were walked.
// Poses go back as joints × 7 forward kinematics with the arrival time of the bytes that
// completed their frame, so the page can show the latency to the pose on screen.
//
// Messages are `{type, …}`. A request (calibrate, replayFile, base, model, xbusConfigure)
// carries an `id` and is answered `{type: 'reply', id, ok: true, result}` or `{type:
// 'reply', id, ok: false, error: {name, message, stack}}` (the compute worker's form);
// everything else the worker sends is an event. The page's side is web/src/clients/live.js.
import initWasm, * as fewimu from 'fewimu';
import fewimuWasmUrl from 'fewimu/fewimu_bg.wasm?url';
import { compileWasm } from './wasm-loader.js';
import { serialiseError } from './errors.js';

/** Reconstruction sites (crates/reconstruction sites.rs) of the view's body sites. */
const SITE_NUMBERS = { lankle: 1, rankle: 2, lwrist: 3, rwrist: 4, trunk: 5 };
/** Output rate of the assembled frames (the knowledge bases' rate). */
const FRAME_RATE_HZ = 25;
/** How often the biometrics estimate is refreshed, and over how much of the trunk's past. */
const BIOMETRICS_EVERY_S = 2;
const BIOMETRICS_WINDOW_S = 30;
/** Stats and events are reported at most this often per connection. */
const STATS_EVERY_MS = 200;

let ready = null;
/** conn id → {decoder, sensorCount, lastStatsMs} */
const conns = new Map();
/** The analysis, rebuilt by `configure`. */
let analysis = null;
/** The knowledge base (and the skeleton it poses) and the biometrics model, kept across
 * configurations: {kb, skeletonBvh, name} and a BiometricsModel. */
let base = null;
let model = null;
/** The page's performance.timeOrigin: its arrival times on this worker's clock. */
let pageOrigin = performance.timeOrigin;
const lagMs = (arrivalMs) => performance.timeOrigin + performance.now() - (pageOrigin + arrivalMs);

function post(msg, transfer = []) {
  self.postMessage(msg, transfer);
}

function start() {
  ready ??= compileWasm(fewimuWasmUrl).then((module) => initWasm({ module_or_path: module }));
  return ready;
}

// ---------------------------------------------------------------- decoding

function openConn({ conn, protocol, timeOrigin }) {
  if (timeOrigin) pageOrigin = timeOrigin;
  closeConn({ conn, final: false, silent: true });
  const decoder = new fewimu.SensorDecoder(protocol);
  conns.set(conn, { decoder, protocol, sensorCount: 0, lastStatsMs: -Infinity, sensors: [] });
}

/** Posts a batch's samples (typed arrays transferred) and feeds the analysis. */
function emitBatch(conn, c, batch, arrivalMs) {
  const n = batch.len;
  // Each sensor with the site its id names, by the core's rule (`siteOfName`).
  if (c.decoder && c.sensorCount !== (c.sensors = c.decoder.sensors().map((x) => ({ ...x, site: fewimu.siteOfName(x.id) ?? null }))).length) {
    c.sensorCount = c.sensors.length;
    post({ type: 'sensors', conn, sensors: c.sensors });
  }
  if (n) {
    const out = {
      sensor: batch.sensor,
      counter: batch.counter,
      timeS: batch.timeS,
      acc: batch.acc,
      gyr: batch.gyr,
      mag: batch.mag,
      quat: batch.quat,
    };
    batch.free();
    analyse(conn, c, out, arrivalMs);
    post({ type: 'samples', conn, arrivalMs, n, ...out }, [out.sensor.buffer, out.counter.buffer, out.timeS.buffer, out.acc.buffer, out.gyr.buffer, out.mag.buffer, out.quat.buffer]);
  } else {
    batch.free();
  }
}

function reportStats(conn, c, force) {
  const now = performance.now();
  if (!force && now - c.lastStatsMs < STATS_EVERY_MS) {
    // Report the last counts too, when the bytes stop.
    c.statsTimer ??= setTimeout(() => {
      c.statsTimer = null;
      if (conns.get(conn) === c) reportStats(conn, c, true);
    }, STATS_EVERY_MS);
    return;
  }
  clearTimeout(c.statsTimer);
  c.statsTimer = null;
  c.lastStatsMs = now;
  const events = c.decoder.drainEvents();
  post({ type: 'stats', conn, stats: c.decoder.stats(), events });
}

function bytesIn({ conn, bytes, arrivalMs }) {
  const c = conns.get(conn);
  if (!c) return;
  const batch = c.decoder.push(new Uint8Array(bytes));
  emitBatch(conn, c, batch, arrivalMs);
  reportStats(conn, c, false);
}

/** The stream of `conn` ended (closed, or disconnected): a trailing partial frame is
 * counted as truncated; the decoder goes (a reconnection starts a fresh one). */
function closeConn({ conn, silent = false }) {
  const c = conns.get(conn);
  if (!c) return;
  const batch = c.decoder.finish();
  emitBatch(conn, c, batch, performance.now());
  if (!silent) finishContacts(conn);
  if (!silent) reportStats(conn, c, true);
  c.decoder.free();
  conns.delete(conn);
  if (!silent) post({ type: 'closed', conn });
}

// ---------------------------------------------------------------- analysis

/**
 * payload: {assign: [{conn, index, key, site, rateHz, calibration (StillCalibration.toObject()) | null}],
 * method, forwardAxis [3], options?}. The knowledge base and the biometrics model are
 * the ones `base` and `model` set. Only the assigned sensors at reconstruction sites go
 * into the frames; the trunk sensor feeds the contacts and the biometrics.
 */
function configure(p) {
  freeAnalysis();
  const a = {
    assign: p.assign ?? [],
    bySensor: new Map(),
    calib: new Map(),
    setup: null,
    siteOrder: [],
    assembler: null,
    recon: null,
    skeleton: null,
    contacts: null,
    trunk: null,
    model: null,
    frames: 0,
    notes: [],
    kdBuildMs: null,
    stepCount: 0,
    lastBiometricsS: -Infinity,
  };
  analysis = a;
  for (const s of a.assign) {
    a.bySensor.set(`${s.conn}/${s.index}`, s);
    if (s.calibration) {
      try {
        a.calib.set(s.key, fewimu.StillCalibration.fromObject(s.calibration));
      } catch (err) {
        a.notes.push(`${s.key}: calibration not applied (${err.message})`);
      }
    }
  }
  // Reconstruction sites in ascending order: the setup's order.
  const sited = a.assign.filter((s) => SITE_NUMBERS[s.site]).sort((x, y) => SITE_NUMBERS[x.site] - SITE_NUMBERS[y.site]);
  const seen = new Set();
  for (const s of sited) {
    if (seen.has(s.site)) {
      a.notes.push(`two sensors on ${s.site}: only the first is used`);
      continue;
    }
    seen.add(s.site);
    a.siteOrder.push(s);
  }
  a.setup = a.siteOrder.map((s) => SITE_NUMBERS[s.site]).join(' ');
  const trunk = a.assign.find((s) => s.site === 'trunk');
  if (trunk) {
    const rate = trunk.rateHz;
    a.trunk = { key: trunk.key, conn: trunk.conn, index: trunk.index, rateHz: rate, acc: [], gyr: [], samples: 0, clock: null, stateL: [], stateR: [], firstFinal: 0 };
    if (rate > 0) {
      try {
        let fwd = p.forwardAxis ?? [0, 0, -1];
        const cal = a.calib.get(trunk.key);
        if (cal) {
          // The trunk's samples reach the detector rotated into the segment frame.
          const R = cal.rotation;
          const v = [0, 1, 2].map((r) => R[3 * r] * fwd[0] + R[3 * r + 1] * fwd[1] + R[3 * r + 2] * fwd[2]);
          const len = Math.hypot(...v) || 1;
          fwd = v.map((x) => x / len);
        }
        a.contacts = new fewimu.ContactStream(rate, Float32Array.from(fwd));
        a.trunk.latencyS = a.contacts.latencyS;
      } catch (err) {
        a.notes.push(`ground contacts: ${err.message}`);
      }
    } else {
      a.notes.push('ground contacts: the trunk sensor’s rate is not known yet');
    }
  }
  if (a.siteOrder.length) {
    a.assembler = new fewimu.FrameAssembler(a.siteOrder.length, FRAME_RATE_HZ);
    a.clocks = a.siteOrder.map(() => null);
  }
  if (base && a.siteOrder.length) {
    let motion = null;
    try {
      const method = p.method ?? 'gccmr';
      // Only GCCMR uses the contacts: OLNG frames never wait for them.
      a.waitForContacts = method === 'gccmr';
      const first = new fewimu.Reconstruction(base.kb, a.setup, method, p.options ?? {});
      a.kdBuildMs = first.kdBuildMs;
      motion = fewimu.readBvh(new TextEncoder().encode(base.skeletonBvh));
      a.recon = first.forMotion(motion, method);
      first.free();
      a.skeleton = motion;
      motion = null;
      a.setupLabel = a.recon.setup;
      a.names = a.skeleton.names;
      a.parents = Int32Array.from(a.skeleton.parents);
    } catch (err) {
      a.notes.push(`reconstruction: ${err.message}`);
      a.recon?.free();
      a.recon = null;
    } finally {
      motion?.free();
    }
  } else if (!a.assign.length) {
    a.notes.push('no sensor streaming: connect one, or replay a recording');
  } else if (!a.siteOrder.length) {
    a.notes.push('no sensor on a reconstruction site (wrists, ankles, lower trunk)');
  } else {
    a.notes.push('no knowledge base chosen: no reconstruction');
  }
  a.model = model;
  post({
    type: 'configured',
    setup: a.setupLabel ?? (a.setup ? `[${a.setup}]` : null),
    sites: a.siteOrder.map((s) => s.key),
    idle: !a.assign.length,
    reconstruction: Boolean(a.recon),
    kdBuildMs: a.kdBuildMs,
    names: a.names ?? null,
    parents: a.parents ?? null,
    contacts: Boolean(a.contacts),
    contactsLatencyS: a.trunk?.latencyS ?? null,
    model: Boolean(a.model),
    notes: a.notes,
  });
}

function freeAnalysis() {
  if (!analysis) return;
  for (const c of analysis.calib.values()) c.free();
  for (const o of [analysis.assembler, analysis.recon, analysis.skeleton, analysis.contacts]) o?.free();
  analysis = null;
}

/** A sensor's clock, s: its counter (or sample time, or sample index) over its rate,
 * started at the arrival of its first sample, so sensors on different ports line up. */
function clockOf(state, rateHz, counter, timeS, arrivalMs) {
  if (!state.started) {
    state.started = true;
    state.t0 = arrivalMs / 1000;
    state.c0 = counter;
    state.s0 = timeS;
    state.i = 0;
  }
  const i = state.i++;
  if (Number.isFinite(counter) && Number.isFinite(state.c0) && rateHz > 0) return state.t0 + (counter - state.c0) / rateHz;
  if (Number.isFinite(timeS) && Number.isFinite(state.s0)) return state.t0 + (timeS - state.s0);
  return state.t0 + i / (rateHz > 0 ? rateHz : 100);
}

function analyse(conn, c, b, arrivalMs) {
  const a = analysis;
  if (!a) return;
  const n = b.sensor.length;
  // Per assigned sensor of this connection: its samples.
  const groups = new Map();
  for (let i = 0; i < n; i++) {
    const s = a.bySensor.get(`${conn}/${b.sensor[i]}`);
    if (!s) continue;
    let g = groups.get(s);
    if (!g) groups.set(s, (g = []));
    g.push(i);
  }
  let pushed = false;
  for (const [s, idx] of groups) {
    const rate = s.rateHz > 0 ? s.rateHz : (c.sensors[s.index]?.rateHz ?? 0);
    const m = idx.length;
    const acc = new Float32Array(3 * m);
    const gyr = new Float32Array(3 * m);
    const t = new Float64Array(m);
    let hasGyr = true;
    s.clock ??= {};
    for (let k = 0; k < m; k++) {
      const i = idx[k];
      for (let d = 0; d < 3; d++) {
        acc[3 * k + d] = b.acc[3 * i + d];
        gyr[3 * k + d] = b.gyr[3 * i + d];
      }
      if (!Number.isFinite(gyr[3 * k])) hasGyr = false;
      t[k] = clockOf(s.clock, rate, b.counter[i], b.timeS[i], arrivalMs);
    }
    const cal = a.calib.get(s.key);
    const accC = cal ? cal.applyAcc(acc) : acc;
    const gyrC = cal && hasGyr ? cal.applyGyr(gyr) : gyr;
    const slot = a.siteOrder.indexOf(s);
    if (slot >= 0 && a.assembler) {
      a.assembler.push(slot, t, accC);
      pushed = true;
    }
    if (a.trunk && s.key === a.trunk.key) trunkSamples(a, accC, gyrC, hasGyr, t);
  }
  if (pushed) frames(a, arrivalMs);
}

/** The trunk's samples: kept for the biometrics window, pushed into the contact stream. */
function trunkSamples(a, acc, gyr, hasGyr, t) {
  const tr = a.trunk;
  const m = acc.length / 3;
  tr.clock ??= { t0: t[0], n0: tr.samples };
  tr.acc.push(acc);
  tr.gyr.push(gyr);
  tr.samples += m;
  // Keep the last BIOMETRICS_WINDOW_S seconds.
  let keep = Math.ceil(BIOMETRICS_WINDOW_S * (tr.rateHz || 100)) * 3;
  let total = tr.acc.reduce((s, x) => s + x.length, 0);
  while (tr.acc.length > 1 && total - tr.acc[0].length >= keep) {
    total -= tr.acc[0].length;
    tr.acc.shift();
    tr.gyr.shift();
  }
  if (a.contacts && hasGyr) {
    try {
      const u = a.contacts.push(acc, gyr);
      contactUpdate(a, u);
    } catch (err) {
      a.notes.push(`ground contacts stopped: ${err.message}`);
      post({ type: 'note', message: `ground contacts stopped: ${err.message}` });
      a.contacts.free();
      a.contacts = null;
    }
  }
  const nowS = t[m - 1];
  if (a.model && nowS - a.lastBiometricsS >= BIOMETRICS_EVERY_S && a.stepCount >= 4) {
    a.lastBiometricsS = nowS;
    biometrics(a);
  }
}

/** The trunk's stream ended (a replay's last byte, a closed port): its remaining frames
 * become final now, as the batch detector sees a recording's end, and the estimate is
 * refreshed with the steps they held. A reconnection continues the same stream. */
function finishContacts(conn) {
  const a = analysis;
  if (!a?.contacts || a.trunk?.conn !== conn) return;
  try {
    contactUpdate(a, a.contacts.finish());
  } catch (err) {
    post({ type: 'note', message: `ground contacts stopped: ${err.message}` });
    return;
  } finally {
    // No later contacts will come: the held frames go on as they are.
    if (a.assembler) reconstructPending(a, true);
  }
  if (a.model && a.stepCount >= 4) biometrics(a);
}

function contactUpdate(a, u) {
  const tr = a.trunk;
  const L = u.left;
  const R = u.right;
  for (let i = 0; i < L.length; i++) {
    tr.stateL.push(L[i]);
    tr.stateR.push(R[i]);
  }
  // Keep about a minute of final states.
  const max = Math.ceil(60 * (tr.rateHz || 100));
  if (tr.stateL.length > 2 * max) {
    const cut = tr.stateL.length - max;
    tr.stateL.splice(0, cut);
    tr.stateR.splice(0, cut);
    tr.firstFinal += cut;
  }
  a.stepCount += u.stepIc.length;
  // How far the final states trail the trunk's newest sample, s.
  const lagS = (tr.samples - (u.firstFrame + L.length)) / (tr.rateHz || 100);
  // Frames held for these contacts can be reconstructed now.
  if (L.length && a.pending?.length) reconstructPending(a);
  if (u.stepIc.length || L.length) post({ type: 'contacts', finalFrames: u.firstFrame + L.length, lagS, steps: a.stepCount, left: L, right: R, firstFrame: u.firstFrame, rateHz: tr.rateHz }, [L.buffer, R.buffer]);
}

/** The final contact states at trunk time `tS`; `null` while they are not final yet,
 * `[0, 0]` (unreliable) where there are none (no trunk stream, or frames long gone). */
function contactsAt(a, tS) {
  const tr = a.trunk;
  if (!a.contacts || !tr?.clock || !(tr.rateHz > 0)) return [0, 0];
  const i = Math.round((tS - tr.clock.t0) * tr.rateHz) + tr.clock.n0 - tr.firstFinal;
  if (i < 0) return [0, 0];
  if (i >= tr.stateL.length) return null;
  return [tr.stateL[i], tr.stateR[i]];
}

/** GCCMR waits for a frame's contacts at most this long past their latency, s: a trunk
 * stream that stalls does not stop the pose. */
const CONTACTS_WAIT_S = 0.5;

function frames(a, arrivalMs) {
  const out = a.assembler.drain();
  const d = 1 + 3 * a.siteOrder.length;
  const count = out.length / d;
  a.pending ??= [];
  for (let f = 0; f < count; f++) {
    a.pending.push({ t: out[f * d], acc: out.slice(f * d + 1, (f + 1) * d), arrivalMs });
  }
  reconstructPending(a);
}

/** Reconstructs the held frames whose contacts are final (GCCMR with the live contacts),
 * or that waited longer than the contacts' latency plus CONTACTS_WAIT_S (`all`: every
 * held frame, the trunk's stream having ended). */
function reconstructPending(a, all = false) {
  const queue = a.pending;
  if (!queue?.length) return;
  const newest = queue[queue.length - 1].t;
  const wait = (a.trunk?.latencyS ?? 0) + CONTACTS_WAIT_S;
  let pose = null;
  let contacts = [0, 0];
  let last = null;
  let count = 0;
  let withContacts = 0;
  const t0 = performance.now();
  while (queue.length) {
    const fr = queue[0];
    let c = contactsAt(a, fr.t);
    if (!c && !a.waitForContacts) c = [0, 0];
    if (!c) {
      if (!all && newest - fr.t < wait) break;
      c = [0, 0];
    }
    queue.shift();
    last = fr;
    count++;
    contacts = c;
    if (c[0] && c[1]) withContacts++;
    if (a.recon) {
      try {
        pose = a.recon.push(fr.acc, Uint8Array.from(c));
      } catch (err) {
        post({ type: 'note', message: `reconstruction stopped: ${err.message}` });
        a.recon.free();
        a.recon = null;
        pose = null;
      }
    }
    a.frames++;
  }
  if (!count) return;
  const arrivalMs = last.arrivalMs;
  const msg = { type: 'frames', count, frames: a.frames, timeS: last.t, arrivalMs, contacts, withContacts, pending: queue.length, workMs: performance.now() - t0, lagMs: lagMs(arrivalMs) };
  const transfer = [];
  if (pose && a.skeleton) {
    const m = fewimu.reconstructionMotion(a.skeleton, pose, FRAME_RATE_HZ);
    msg.fk = m.forwardKinematics();
    m.free();
    transfer.push(msg.fk.buffer);
  }
  // The last frame's calibrated accelerations, for the readout.
  msg.acc = last.acc;
  transfer.push(msg.acc.buffer);
  post(msg, transfer);
}

function concat(parts) {
  const out = new Float32Array(parts.reduce((s, x) => s + x.length, 0));
  let o = 0;
  for (const p of parts) {
    out.set(p, o);
    o += p.length;
  }
  return out;
}

function biometrics(a) {
  const tr = a.trunk;
  try {
    const r = a.model.predict(tr.rateHz, concat(tr.acc), concat(tr.gyr));
    post({ type: 'biometrics', aggregate: r.aggregate, steps: r.stepCount, windowS: tr.acc.reduce((s, x) => s + x.length, 0) / 3 / tr.rateHz });
  } catch (err) {
    post({ type: 'biometrics', error: err.message });
  }
}

// ---------------------------------------------------------------- calibration, replay

/** payload: {acc: Float32Array, gyr: Float32Array, rateHz, segmentUp?: Float32Array}. */
function calibrate({ id, acc, gyr, rateHz, site }) {
  try {
    let segmentUp;
    const n = SITE_NUMBERS[site];
    if (n && base) segmentUp = base.kb.siteUp(n);
    const c = fewimu.calibrateStill(acc, gyr ?? new Float32Array(0), rateHz, segmentUp);
    const out = { segmentUp: segmentUp ?? null, gravity: c.gravity, gyroBias: c.gyroBias, rotation: c.rotation, accSdMps2: c.accSdMps2, gyrSdRads: c.gyrSdRads, samples: c.samples, data: c.toObject() };
    c.free();
    post({ type: 'reply', id, ok: true, result: out });
  } catch (err) {
    post({ type: 'reply', id, ok: false, error: serialiseError(err) });
  }
}

/** A file to replay: an IMU text file the readers know (encoded here), or a capture of
 * Xbus / line bytes played as it is. */
function replayFile({ id, bytes, name, protocol }) {
  try {
    const u8 = new Uint8Array(bytes);
    if (/\.(bin|xbus|mtb|line|cap)$/i.test(name) || !fewimu.detectFormat(u8)) {
      // A capture: decode once to learn its sensors and rates, for the pacing.
      // The bytes say their protocol (the encoding choice is for text files).
      const dec = new fewimu.SensorDecoder('auto');
      const b1 = dec.push(u8);
      const b2 = dec.finish();
      const samples = b1.len + b2.len;
      b1.free();
      b2.free();
      const sensors = dec.sensors();
      const stats = dec.stats();
      dec.free();
      if (!samples) throw new Error(`${name}: no sample decoded (${stats.bytes} bytes, ${stats.discardedBytes} discarded, ${stats.checksumErrors} checksum errors): not an Xbus or line-protocol capture, nor an IMU text file the readers know`);
      const rate = sensors.find((s) => s.rateHz > 0)?.rateHz ?? 100;
      const perSensor = samples / Math.max(1, sensors.length);
      const streams = [{ label: name, protocol: 'auto', bytes: u8, samples, durationS: perSensor / rate, sensors: sensors.map((s) => ({ id: s.id, site: fewimu.siteOfName(s.id) ?? fewimu.siteOfName(name) ?? null })) }];
      post({ type: 'reply', id, ok: true, result: { name, streams } }, [u8.buffer]);
      return;
    }
    const rec = fewimu.readImu(u8);
    try {
      // The core's rules: the site a file's name gives, the id a protocol can send.
      const site = fewimu.siteOfName(name) ?? null;
      const wire = protocol === 'line' ? 'line' : 'xbus';
      const s = fewimu.encodeImu(wire, name, rec);
      const streams = [{ label: name, protocol: wire, bytes: s.bytes, samples: s.samples, durationS: s.durationS, sensors: [{ id: s.sensorId, site }] }];
      post({ type: 'reply', id, ok: true, result: { name, streams } }, [s.bytes.buffer]);
    } finally {
      rec.free();
    }
  } catch (err) {
    post({ type: 'reply', id, ok: false, error: serialiseError(err) });
  }
}

/** payload: {bytes, skeletonBvh, name}: the knowledge base of the reconstruction. */
function setBase({ bytes, skeletonBvh, name, id }) {
  base?.kb.free();
  base = null;
  if (bytes) {
    try {
      base = { kb: fewimu.KnowledgeBase.fromBytes(new Uint8Array(bytes)), skeletonBvh, name };
    } catch (err) {
      post({ type: 'reply', id, ok: false, error: { ...serialiseError(err), message: `${name}: ${err.message}` } });
      return;
    }
  }
  post({ type: 'reply', id, ok: true, result: base ? { name, frames: base.kb.frames } : null });
}

/** payload: {bytes}: a biometrics model (BiometricsModel.toBytes), or none. */
function setModel({ bytes, id }) {
  if (analysis) analysis.model = null;
  model?.free();
  model = null;
  if (bytes) {
    try {
      model = fewimu.BiometricsModel.fromBytes(new Uint8Array(bytes));
    } catch (err) {
      post({ type: 'reply', id, ok: false, error: serialiseError(err) });
      return;
    }
  }
  if (analysis) analysis.model = model;
  post({ type: 'reply', id, ok: true, result: model ? { sensor: model.sensor, rateHz: model.rateHz, trainedSubjects: model.trainedSubjects } : null });
}

function xbusConfigure({ id, rateHz }) {
  const bytes = fewimu.xbusConfigure(rateHz);
  post({ type: 'reply', id, ok: true, result: bytes }, [bytes.buffer]);
}

const handlers = { open: openConn, bytes: bytesIn, close: closeConn, configure, calibrate, replayFile, base: setBase, model: setModel, xbusConfigure, stop: freeAnalysis };

const backlog = [];
self.addEventListener('message', async ({ data }) => {
  backlog.push(data);
  if (backlog.length > 1) return;
  try {
    await start();
  } catch (err) {
    post({ type: 'fatal', message: `the live worker could not start the wasm module: ${err.message}` });
    return;
  }
  while (backlog.length) {
    const m = backlog[0];
    try {
      handlers[m.type]?.(m);
    } catch (err) {
      post({ type: 'note', message: `${m.type}: ${err.message}` });
      if (m.id !== undefined) post({ type: 'reply', id: m.id, ok: false, error: serialiseError(err) });
    }
    backlog.shift();
  }
});
