// Sensors view, the Live analysis panel: the knowledge base of the reconstruction (a
// stored one, or one built from a query), the method, the trunk sensor's forward axis,
// and the live worker's configuration from the sensors at reconstruction sites.
import { h, fmt } from './ui.js';
import { ReconstructionClient } from '../clients/reconstruction.js';
import { RecordingClient } from '../clients/recording.js';
import { rateOf } from './sensors-list.js';

const FORWARD = [['0,0,-1', '−z (Xsens MTw flat on the back)'], ['0,0,1', '+z (Mobilise-D)'], ['1,0,0', '+x'], ['-1,0,0', '−x'], ['0,1,0', '+y'], ['0,-1,0', '−y']];

/**
 * Builds the Live analysis controls; sets `st.scheduleConfigure`, `st.configureNow`,
 * `st.onConfigured`, `st.loadBases`.
 * @returns {{controls: Node[], info: HTMLElement}} the side bar's controls (the model's
 *   go after them) and the analysis' state line (last)
 */
export function mountLiveAnalysis(st, bridge) {
  const reconstruction = new ReconstructionClient(bridge);
  const recording = new RecordingClient(bridge);
  const { root, sensors, conns, alert } = st;
  const baseSel = h('select', { id: 'ss-base', 'aria-label': 'knowledge base' });
  const baseQuery = h('textarea', { id: 'ss-base-query', rows: 2, spellcheck: 'false', 'aria-label': 'SQL selecting the base motions' });
  const baseBuildBtn = h('button', { type: 'button', id: 'ss-base-build' }, 'Build base');
  const methodSel = h('select', { id: 'ss-method', 'aria-label': 'method' }, h('option', { value: 'gccmr' }, 'GCCMR (ground contacts)'), h('option', { value: 'olng' }, 'OLNG'));
  const forwardSel = h('select', { id: 'ss-forward', 'aria-label': 'trunk sensor forward axis' }, ...FORWARD.map(([v, t]) => h('option', { value: v }, t)));
  const analysisInfo = h('div', { class: 'hint', id: 'ss-analysis-info' });
  const controls = [
    h('h2', {}, 'Live analysis'),
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Knowledge base (reconstruction)'), baseSel),
    h('details', { class: 'ss-build' }, h('summary', { class: 'hint' }, 'build a base from a query'), baseQuery, baseBuildBtn),
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Method'), methodSel),
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Trunk sensor forward axis (contacts)'), forwardSel),
  ];

  let configureTimer = null;
  function scheduleConfigure() {
    clearTimeout(configureTimer);
    configureTimer = setTimeout(configureLive, 150);
  }
  /** Configures now (a replay about to play), not after the usual pause. */
  function configureNow() {
    clearTimeout(configureTimer);
    configureLive();
  }

  function configureLive() {
    const assign = [];
    for (const s of sensors.values()) {
      if (!s.active || !s.site) continue;
      const c = conns.get(s.connId);
      if (!c || c.conn.state !== 'open') continue;
      assign.push({ conn: s.connId, index: s.index, key: s.key, site: s.site, rateHz: rateOf(s), calibration: s.calibration?.data ?? null });
    }
    const forwardAxis = forwardSel.value.split(',').map(Number);
    const sig = JSON.stringify({ assign, forwardAxis, method: methodSel.value, base: st.baseInfo?.name, model: st.modelInfo?.id });
    if (st.configured?.sig === sig) return;
    st.configured = { sig };
    // A trunk sensor whose rate is not known yet: configure again once it is measured.
    if (assign.some((a) => !(a.rateHz > 0))) setTimeout(scheduleConfigure, 1200);
    st.live.configure({ assign, forwardAxis, method: methodSel.value });
  }
  methodSel.addEventListener('change', scheduleConfigure);
  forwardSel.addEventListener('change', scheduleConfigure);

  function onConfigured(m) {
    const setupText = m.setup ? `setup ${m.setup}` : m.idle ? 'no sensor streaming' : 'no reconstruction site';
    analysisInfo.replaceChildren(...[
      m.reconstruction ? h('div', { class: 'ok' }, `reconstructing ${setupText}`) : null,
      m.contacts ? h('div', {}, `contacts from the lower trunk (final after ${fmt(m.contactsLatencyS, 1, ' s')})`) : h('div', { class: 'hint' }, 'no lower-trunk sensor: no ground contacts (GCCMR runs as OLNG)'),
      m.model ? h('div', {}, 'biometrics model loaded') : null,
      ...m.notes.map((n) => h('div', { class: 'warn' }, n)),
    ].filter(Boolean));
    root.dataset.reconstruction = String(m.reconstruction);
    if (m.contacts) st.contactsLatencyS = m.contactsLatencyS;
    st.showPoseSetup(m, setupText);
  }

  async function loadBases(select) {
    let info;
    try {
      info = await reconstruction.options();
    } catch (err) {
      alert(`the knowledge bases could not be listed: ${err.message}`, 'error', 'bases');
      return;
    }
    const keep = select || baseSel.value || st.baseInfo?.name;
    baseSel.replaceChildren(h('option', { value: '' }, info.bases.length ? '— none (no reconstruction) —' : 'none stored: build one below or in the Reconstruction view'),
      ...info.bases.map((b) => h('option', { value: b.name, selected: b.name === keep }, `${b.name} · ${b.frames.toLocaleString('en')} frames`)));
    if (!baseQuery.value) baseQuery.value = `${info.defaultQuery} LIMIT 12`;
    if (!keep && info.bases.length) {
      baseSel.value = info.bases[0].name;
    }
    root.dataset.bases = String(info.bases.length);
    if (!info.bases.length) {
      st.poseNote.replaceChildren('The live pose needs a knowledge base, and this database has none yet: ',
        h('button', { type: 'button', id: 'ss-base-first', onclick: () => baseBuildBtn.click() }, 'Build one from its motions'));
    }
    if (baseSel.value && baseSel.value !== st.baseInfo?.name) await chooseBase();
  }

  async function chooseBase() {
    const name = baseSel.value;
    if (!name) {
      await st.live.base({ bytes: null });
      st.baseInfo = null;
      scheduleConfigure();
      return;
    }
    analysisInfo.textContent = `loading base “${name}”…`;
    try {
      const out = await recording.liveBase({ base: name });
      const r = await st.live.base({ bytes: out.bytes.buffer, skeletonBvh: out.skeletonBvh, name }, { transfer: [out.bytes.buffer] });
      st.baseInfo = { name, frames: r.frames, motionIds: out.motionIds ?? [] };
      analysisInfo.textContent = `base “${name}”: ${r.frames.toLocaleString('en')} frames`;
      st.pickReplayDefault();
    } catch (err) {
      st.baseInfo = null;
      alert(`knowledge base: ${err.message}`, 'error', 'base');
    }
    st.configured = null;
    scheduleConfigure();
  }
  baseSel.addEventListener('change', chooseBase);

  baseBuildBtn.addEventListener('click', async () => {
    baseBuildBtn.disabled = true;
    const name = `live ${new Date().toISOString().slice(0, 16).replace('T', ' ')}`;
    try {
      const out = await reconstruction.build({ query: baseQuery.value, name, mirror: true }, {
        onProgress: (p) => (analysisInfo.textContent = p.stage === 'loading' ? `base: reading take ${p.done + 1} of ${p.total}` : p.stage === 'building' ? `base: clip ${p.done} of ${p.total}` : `base: ${p.stage}`),
      });
      analysisInfo.textContent = `base “${out.name}”: ${out.frames.toLocaleString('en')} frames from ${out.takes} takes`;
      await loadBases(out.name);
    } catch (err) {
      alert(`the base could not be built: ${err.message}`, 'error', 'base');
    } finally {
      baseBuildBtn.disabled = false;
    }
  });

  Object.assign(st, { scheduleConfigure, configureNow, onConfigured, loadBases });
  return { controls, info: analysisInfo };
}
