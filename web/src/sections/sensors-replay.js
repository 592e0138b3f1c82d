// Sensors view, the Replay panel: an IMU recording of the database or files, encoded by
// the project's encoder and fed through port-shaped objects at the recording's pace or
// faster, through the same path as live sensors: the demo without sensors.
import { h, plural } from './ui.js';
import { RecordingClient } from '../clients/recording.js';
import { ReplayPort } from './sensors-serial.js';
import { MAX_SENSORS } from './sensors-list.js';

const SPEEDS = [['1', '×1 (real time)'], ['2', '×2'], ['4', '×4'], ['10', '×10'], ['Infinity', 'as fast as possible']];

/**
 * Builds the Replay panel (its select joins `st.sourceSelects`); sets `st.loadSources`,
 * `st.pickReplayDefault`, `st.replayDone`, `st.replayProgress`.
 * @returns {Node[]} the panel's part of the side bar
 */
export function mountReplay(st, bridge) {
  const recording = new RecordingClient(bridge);
  const { root, alert } = st;
  const replaySource = h('select', { id: 'ss-replay-source', 'aria-label': 'recording to replay' }, h('option', { value: '' }, 'loading…'));
  const replayFile = h('input', { type: 'file', id: 'ss-replay-file', multiple: true, accept: '.txt,.csv,.tsv,.bin,.xbus,.line,.cap', 'aria-label': 'recording files to replay' });
  const replayProtocol = h('select', { id: 'ss-replay-protocol', 'aria-label': 'replay protocol' }, h('option', { value: 'xbus' }, 'as Xbus (one port per sensor)'), h('option', { value: 'line' }, 'as line protocol'));
  const replaySpeed = h('select', { id: 'ss-replay-speed', 'aria-label': 'replay speed' }, ...SPEEDS.map(([v, t]) => h('option', { value: v }, t)));
  const replayBtn = h('button', { type: 'button', class: 'primary', id: 'ss-replay' }, 'Replay');
  const replayStopBtn = h('button', { type: 'button', id: 'ss-replay-stop', disabled: true }, 'Stop replay');
  const replayInfo = h('div', { class: 'hint', id: 'ss-replay-info' });
  const replayNote = h('div', { class: 'hint', id: 'ss-replay-note' });
  st.sourceSelects.push(replaySource);
  const side = [
    h('h2', {}, 'Replay — no sensor needed'),
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'An IMU recording of the database'), replaySource),
    replayNote,
    h('label', { class: 'field' }, h('span', { class: 'hint' }, '…or files (IMU text, or an Xbus/line capture .bin)'), replayFile),
    h('div', { class: 'row two' }, replayProtocol, replaySpeed),
    h('div', { class: 'row' }, replayBtn, replayStopBtn),
    replayInfo,
  ];

  let sourcesList = [];
  async function loadSources(select) {
    try {
      sourcesList = await recording.sources();
    } catch (err) {
      alert(`the recordings could not be listed: ${err.message}`, 'error', 'sources');
      return;
    }
    const opts = (sel, keep) => {
      const v = select ?? (Number(sel.value) || null);
      sel.replaceChildren(...(sourcesList.length
        ? sourcesList.map((m) => h('option', { value: String(m.motionId), selected: m.motionId === v }, `${m.name} (${m.source ?? '—'}, ${plural(m.files.length, 'sensor')}, ${m.durationS.toFixed(0)} s)`))
        : [h('option', { value: '' }, keep)]));
    };
    for (const sel of st.sourceSelects) opts(sel, 'no IMU recording in this database');
    root.dataset.sources = String(sourcesList.length);
    pickReplayDefault();
  }

  // Until the user picks a recording, the replay offers one the chosen base has not seen.
  let replayPicked = false;
  function pickReplayDefault() {
    const baseInfo = st.baseInfo;
    const inBase = new Set(baseInfo?.motionIds ?? []);
    if (!replayPicked && baseInfo) {
      const fresh = sourcesList.find((m) => !inBase.has(m.motionId) && m.files.some((f) => f.site === 'trunk'));
      if (fresh) replaySource.value = String(fresh.motionId);
    }
    const id = Number(replaySource.value);
    replayNote.textContent = !id || !baseInfo ? ''
      : inBase.has(id) ? `This take is in the base “${baseInfo.name}”: the reconstruction has seen it.`
        : `Not in the base “${baseInfo.name}”: the reconstruction has not seen this take.`;
    replayNote.dataset.inBase = String(inBase.has(id));
  }

  async function startReplay() {
    stopReplay();
    const speed = Number(replaySpeed.value);
    const protocol = replayProtocol.value;
    replayBtn.disabled = true;
    replayInfo.textContent = 'preparing…';
    let streams = [];
    let name = '';
    try {
      const files = [...(replayFile.files ?? [])];
      if (files.length) {
        for (const f of files) {
          const bytes = await f.arrayBuffer();
          const out = await st.live.replayFile({ bytes, name: f.name, protocol }, { transfer: [bytes] });
          streams.push(...out.streams);
        }
        name = files.map((f) => f.name).join(', ');
      } else {
        const motionId = Number(replaySource.value);
        if (!motionId) throw new Error('choose a recording of the database, or files');
        const out = await recording.replay({ motionId, protocol });
        streams = out.streams;
        name = out.name;
      }
      if (streams.length > MAX_SENSORS) throw new Error(`${name}: ${streams.length} sensors, at most ${MAX_SENSORS} play at once`);
      const replay = { conns: [], name, speed, t0: performance.now(), durationS: Math.max(...streams.map((s) => s.durationS)) };
      st.replay = replay;
      // The latency figures are this replay's.
      st.latencies.length = 0;
      st.contactsLagMaxS = 0;
      st.framesWithContacts = 0;
      st.framesSinceReplay = 0;
      st.received.length = 0;
      root.dataset.replay = 'running';
      for (const s of streams) {
        const port = new ReplayPort(s.bytes, { durationS: s.durationS, speed, label: `replay · ${s.label}` });
        // The sites the worker found for the stream (the recording's, else the core's rule on the name).
        const hints = Object.fromEntries(s.sensors.map((x) => [x.id, x.site ?? '']));
        hints['*'] = s.sensors[0]?.site ?? '';
        const c = await st.openPort(port, { protocol: s.protocol, baudRate: 0, replay: true, siteHints: hints });
        st.replay.conns.push(c);
      }
      // Every stream's first bytes name its sensors; the analysis is set up for all of
      // them before the streams play on (at most 2 s of waiting).
      const want = streams.reduce((n, s) => n + s.sensors.length, 0);
      const t0 = performance.now();
      while (performance.now() - t0 < 2000 && st.replay.conns.reduce((n, c) => n + c.sessionKeys.size, 0) < want) await new Promise((r) => setTimeout(r, 20));
      st.configureNow();
      for (const c of st.replay.conns) c.conn.port.release();
      replayStopBtn.disabled = false;
      replayInfo.textContent = `${name}: ${plural(streams.length, 'stream')} at ${Number.isFinite(speed) ? `×${speed}` : 'full speed'}, ${st.replay.durationS.toFixed(1)} s of data`;
    } catch (err) {
      alert(`replay: ${err.message}`, 'error', 'replay');
      replayInfo.textContent = '';
      st.replay = null;
      delete root.dataset.replay;
    } finally {
      replayBtn.disabled = false;
    }
  }
  replayBtn.addEventListener('click', startReplay);
  replaySource.addEventListener('change', () => {
    replayFile.value = '';
    replayPicked = true;
    pickReplayDefault();
  });

  function replayDone(c) {
    const replay = st.replay;
    if (!replay?.conns.includes(c)) return;
    if (replay.conns.every((x) => x.conn.state !== 'open' && x.conn.state !== 'opening')) {
      replayInfo.textContent = `${replay.name}: replay finished in ${((performance.now() - replay.t0) / 1000).toFixed(1)} s`;
      root.dataset.replay = 'done';
      replayStopBtn.disabled = true;
    }
  }

  function stopReplay() {
    if (!st.replay) return;
    for (const c of st.replay.conns) st.removeConn(c);
    st.replay = null;
    replayStopBtn.disabled = true;
    delete root.dataset.replay;
  }
  replayStopBtn.addEventListener('click', () => {
    const r = st.replay;
    if (!r) return;
    for (const c of r.conns) if (c.conn.state === 'open') c.conn.close();
    replayInfo.textContent = `${r.name}: replay stopped`;
    replayStopBtn.disabled = true;
    root.dataset.replay = 'stopped';
  });

  /** The share of the running replay played so far, on `#ss-replay-info`. */
  function replayProgress() {
    if (st.replay && root.dataset.replay === 'running') {
      const done = st.replay.conns.reduce((m, c) => Math.min(m, c.conn.port.progress ?? 1), 1);
      replayInfo.dataset.progress = done.toFixed(3);
    }
  }

  Object.assign(st, { loadSources, pickReplayDefault, replayDone, replayProgress });
  return side;
}
