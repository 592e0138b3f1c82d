// Sensors section: live IMUs over Web Serial (Xsens Xbus MTData2 or the fewimu line
// protocol), up to four sensors on several ports. Each port's bytes go, as they arrive,
// to the live worker (web/src/worker/live.js: its own wasm instance, one decoder per
// port; the page speaks to it through LiveClient, web/src/clients/live.js), which sends
// every decoded sample back and runs the live analysis: calibrated 25 Hz frames of the
// sensors at reconstruction sites, ground contacts from the lower trunk, the full-body
// reconstruction of a stored knowledge base, the biometrics estimate. The page plots
// each sensor's acceleration, keeps every sample of a recording and appends it to the
// database about every second (the compute worker, web/src/worker/recording.js), shows
// the pose in the three.js viewer and the latency from the bytes' arrival to the pose on
// screen. Replay plays any IMU recording of the database or a file through the same path
// (encoded by the project's encoder, fed by a port-shaped object at the recording's pace
// or faster): the demo without sensors.
//
// The view is one module per panel, each building its own DOM over one shared state
// object `st` (below): sensors-ports.js (Connect, the ports), sensors-list.js (the
// sensors, the status), sensors-calibration.js, sensors-recording.js (Record, Export),
// sensors-replay.js, sensors-analysis.js (Live analysis: base, method, configuration),
// sensors-biometrics.js (the model, the estimate), sensors-pose.js (the pose, latency,
// contacts); sensors-sites.js, sensors-serial.js and sensors-plot.js are their helpers.
// A panel reads the state and calls the others through the functions they put on `st`.
import { h } from './ui.js';
import { drawRing } from './sensors-plot.js';
import { mountPorts, totalStats } from './sensors-ports.js';
import { mountSensorList, PLOT_SPAN_S } from './sensors-list.js';
import { mountCalibration } from './sensors-calibration.js';
import { mountRecording } from './sensors-recording.js';
import { mountReplay } from './sensors-replay.js';
import { mountLiveAnalysis } from './sensors-analysis.js';
import { mountLiveBiometrics } from './sensors-biometrics.js';
import { mountPose } from './sensors-pose.js';
import { LiveClient } from '../clients/live.js';

export function mountSensors(root, bridge = window.fewimu?.bridge) {
  const supported = 'serial' in navigator;
  const alertBox = h('div', { class: 'ss-alerts', id: 'ss-alert', role: 'alert' });

  // ---------------------------------------------------------------- the shared state
  const st = {
    root,
    supported,
    /** connection id → {conn, sessionKeys: Map(index → key), stats, doneStats, events, el} */
    conns: new Map(),
    /** key → sensor */
    sensors: new Map(),
    replay: null, // {conns: [], name, speed, t0, durationS}
    recording: null,
    calibration: null, // a running calibration
    baseInfo: null, // {name, frames, motionIds}
    modelInfo: null,
    configured: null,
    viewer: null,
    /** Bytes → pose on screen, ms. */
    latencies: [],
    /** Bytes → pose received on the main thread (before it is drawn), ms. */
    received: [],
    frameCount: 0,
    totalFrames: 0,
    lastFrameMsg: null,
    /** The selects that list the database's IMU recordings. */
    sourceSelects: [],
    alert,
    clearAlert,
    api: null,
    /** The live worker's client (clients/live.js), set below. */
    live: null,
  };

  // ---------------------------------------------------------------- alerts
  function alert(message, kind = 'error', key) {
    if (key) alertBox.querySelector(`[data-key="${CSS.escape(key)}"]`)?.remove();
    const el = h('div', { class: `ss-alert ${kind}`, dataset: { key: key ?? '' } }, h('span', {}, message),
      h('button', { type: 'button', class: 'ss-dismiss', 'aria-label': 'dismiss', onclick: () => el.remove() }, '×'));
    alertBox.append(el);
    while (alertBox.children.length > 6) alertBox.firstChild.remove();
    return el;
  }
  function clearAlert(key) {
    alertBox.querySelector(`[data-key="${CSS.escape(key)}"]`)?.remove();
  }

  // ---------------------------------------------------------------- the panels
  const replaySide = mountReplay(st, bridge);
  const portsSide = mountPorts(st);
  const recordSide = mountRecording(st, bridge);
  const analysis = mountLiveAnalysis(st, bridge);
  const bio = mountLiveBiometrics(st, bridge);
  const list = mountSensorList(st);
  const calib = mountCalibration(st);
  const pose = mountPose(st);

  const side = h('aside', { class: 'analysis-side ss-side' },
    ...replaySide, ...portsSide, ...recordSide, ...analysis.controls, ...bio.controls, analysis.info);
  const main = h('div', { class: 'analysis-main ss-main' },
    h('div', { class: 'an-head' }, h('div', { class: 'an-title' }, h('strong', {}, 'Live sensors')), calib.button, list.status),
    alertBox,
    calib.info,
    h('div', { class: 'ss-live-grid' }, pose.figure, h('div', { class: 'ss-live-side' }, pose.latency, pose.contacts, h('figure', { class: 'an-plot' }, h('figcaption', {}, h('span', {}, 'Biometrics estimate')), bio.box))),
    list.box);
  root.append(h('div', { class: 'analysis sensors' }, side, main));

  // ---------------------------------------------------------------- the live worker
  const live = new LiveClient(new Worker(new URL('../worker/live.js', import.meta.url), { type: 'module', name: 'fewimu-live' }));
  live.on('failed', (m) => alert(`the live worker failed: ${m.message || 'could not start'}`));
  live.on('sensors', (m) => st.onSensors(m.conn, m.sensors));
  live.on('samples', (m) => st.onSamples(m));
  live.on('stats', (m) => st.onConnStats(m.conn, m.stats, m.events));
  live.on('closed', (m) => st.onConnClosed(m.conn));
  live.on('configured', (m) => st.onConfigured(m));
  live.on('frames', (m) => st.onFrames(m));
  live.on('contacts', (m) => st.onContacts(m));
  live.on('biometrics', (m) => st.onBiometrics(m));
  live.on('note', (m) => alert(m.message, 'warn', `note:${m.message.slice(0, 40)}`));
  live.on('fatal', (m) => alert(m.message));
  st.live = live;

  // ---------------------------------------------------------------- the animation frame
  let lastSlow = 0;
  function tick() {
    requestAnimationFrame(tick);
    if (root.hidden) return;
    const now = performance.now();
    pose.frame(now);
    for (const s of st.sensors.values()) if (s.canvas && s.el.isConnected) drawRing(s.canvas, s.ring, PLOT_SPAN_S);
    pose.contactsFrame();
    if (now - lastSlow > 250) {
      lastSlow = now;
      for (const s of st.sensors.values()) if (s.el) st.renderSensorCounts(s);
      for (const c of st.conns.values()) if (c.dirty) st.renderConnStats(c);
      pose.slow();
      if (st.recording) st.showRecording();
      st.replayProgress();
    }
  }
  requestAnimationFrame(tick);

  window.addEventListener('fewimu:section', (e) => {
    const mine = e.detail === root.id;
    if (mine) {
      st.loadSources();
      st.loadBases().then(st.loadStoredModel);
      st.listGranted();
      st.viewer?.resize?.();
    }
  });
  if (!root.hidden) {
    st.loadSources();
    st.loadBases().then(st.loadStoredModel);
    st.listGranted();
  }

  const api = {
    supported,
    lastCsv: null,
    get sensors() {
      return [...st.sensors.values()].map((s) => ({ key: s.key, id: s.id, site: s.site, device: s.device, samples: s.samples, dropped: s.dropped, active: s.active, calibration: s.calibration }));
    },
    get ports() {
      return [...st.conns.values()].map((c) => ({ id: c.conn.id, label: c.conn.label, state: c.conn.state, protocol: c.conn.protocol, sessions: c.conn.sessions, stats: totalStats(c) }));
    },
    get recording() {
      const r = st.recording;
      return r ? { motionId: r.motionId, samples: r.samples, stored: r.stored } : null;
    },
    get latencies() {
      return st.latencies.slice();
    },
    get frames() {
      return st.frameCount;
    },
    /** Frames reconstructed since the page opened (every configuration). */
    get totalFrames() {
      return st.totalFrames;
    },
    get received() {
      return st.received.slice();
    },
    /** The live contacts since the last replay started: the largest delay of their final
     * states behind the trunk's newest sample (s), and the frames reconstructed with them. */
    get liveContacts() {
      return { lagMaxS: st.contactsLagMaxS ?? null, framesWith: st.framesWithContacts ?? 0, frames: st.framesSinceReplay ?? 0, latencyS: st.contactsLatencyS ?? null };
    },
    get viewer() {
      return st.viewer;
    },
    reloadSources: (select) => st.loadSources(select),
    reloadBases: (select) => st.loadBases(select),
  };
  st.api = api;
  return api;
}
