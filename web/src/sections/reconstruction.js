// Reconstruction section: full-body motion from accelerometers on both wrists and the
// lower trunk, plus foot ground contacts (dissertation ch. 3). A knowledge base is built
// in the compute worker from the skeletal takes of the motions an SQL query selects
// (progress per clip) and stored in the database; a test motion — left out of the base
// when it is in it — gets simulated sensors of the chosen setup (Table 3.2, A–H) and is
// reconstructed by OLNG (Tautges et al. 2011) and GCCMR (§3.4.2). Shown: the ground truth
// (red), OLNG (green) and GCCMR (blue) on one clock, as Figs 3.14–3.16; the per-frame
// error over time (uPlot) beside them; RMS error per method, per-stage milliseconds per
// frame and frames per second as cards. Everything heavy runs in the worker.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import { h, FONT, hex, fmt, plural, card, swatch, progressRow, jobRow } from './ui.js';
import { ReconstructionClient } from '../clients/reconstruction.js';
import { SkeletonViewer, PALETTE } from '../viewer/skeleton-viewer.js';

/** The dissertation's colours: ground truth red, OLNG green, GCCMR blue. */
export const METHOD_COLORS = { truth: PALETTE.groundTruth, olng: PALETTE.baseline, gccmr: PALETTE.reconstruction };
const METHOD_NAMES = { olng: 'OLNG', gccmr: 'GCCMR' };
const SETUPS = {
  A: '[5] lower trunk',
  B: '[3 4] both wrists',
  C: '[3 5] left wrist, trunk',
  D: '[4 5] right wrist, trunk',
  E: '[3 4 5] wrists + trunk (standard)',
  F: '[1 2] both ankles',
  G: '[1 2 5] ankles + trunk',
  H: '[1 2 3 4] ankles + wrists',
};

export function mountReconstruction(root, bridge = window.fewimu?.bridge) {
  const reconstruction = new ReconstructionClient(bridge);
  // ---- the base
  const query = h('textarea', { id: 'rc-query', rows: 3, spellcheck: 'false', 'aria-label': 'SQL query selecting the base motions' });
  const baseName = h('input', { type: 'text', id: 'rc-name', 'aria-label': 'name of the base', placeholder: 'name' });
  const mirror = h('input', { type: 'checkbox', id: 'rc-mirror' });
  const sitesText = h('textarea', { id: 'rc-sites', rows: 3, spellcheck: 'false', 'aria-label': 'site map (JSON)',
    placeholder: '{"left ankle": {"joint": "shin_L", "towards": "foot_L", "share": 0.9}, "lower trunk": "pelvis"}' });
  const buildBtn = h('button', { type: 'button', class: 'primary', id: 'rc-build', title: 'the skeletal takes of the query’s motion_id (or id) column, at 25 Hz' }, 'Build base');
  const baseSel = h('select', { id: 'rc-base', 'aria-label': 'stored knowledge base' });
  const deleteBtn = h('button', { type: 'button', id: 'rc-delete' }, 'Delete');
  const baseInfo = h('div', { class: 'hint', id: 'rc-base-info' });

  // ---- the test
  const motionSel = h('select', { id: 'rc-motion', 'aria-label': 'test motion' });
  const setupSel = h('select', { id: 'rc-setup', 'aria-label': 'sensor setup' }, ...Object.entries(SETUPS).map(([k, v]) => h('option', { value: k, selected: k === 'E' }, `${k} ${v}`)));
  const methodSel = h('select', { id: 'rc-method', 'aria-label': 'method' },
    h('option', { value: 'both' }, 'OLNG and GCCMR'), h('option', { value: 'gccmr' }, 'GCCMR (ground contacts)'), h('option', { value: 'olng' }, 'OLNG'));
  const contactsSel = h('select', { id: 'rc-contacts', 'aria-label': 'ground contacts' },
    h('option', { value: 'annotated' }, 'from the motion (annotated)'), h('option', { value: 'estimated' }, 'estimated from the trunk sensor'));
  const noise = h('input', { type: 'checkbox', id: 'rc-noise' });
  const kInput = h('input', { type: 'number', id: 'rc-k', min: 1, max: 65536, step: 1, placeholder: 'auto', 'aria-label': 'K neighbours' });
  const mInput = h('input', { type: 'number', id: 'rc-window', min: 1, max: 200, step: 1, value: 13, 'aria-label': 'M window' });
  const iInput = h('input', { type: 'number', id: 'rc-candidates', min: 1, max: 4096, step: 1, value: 64, 'aria-label': 'I candidates' });
  const runBtn = h('button', { type: 'button', class: 'primary', id: 'rc-run', disabled: true }, 'Reconstruct');

  const side = h('aside', { class: 'analysis-side' },
    h('h2', {}, 'Knowledge base'),
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Motions (SQL: a motion_id or id column)'), query),
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Name'), baseName),
    h('label', { class: 'bm-check' }, mirror, ' add mirrored copies'),
    h('details', { class: 'rc-sites' }, h('summary', { class: 'hint' }, 'Sensor sites (a skeleton whose joint names are not known)'),
      h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Site map, JSON: a joint per site, or {joint, towards, share}; sites left out are found by the rules'), sitesText)),
    buildBtn,
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Stored bases'), baseSel),
    h('div', { class: 'row' }, deleteBtn),
    baseInfo,
    h('h2', {}, 'Test'),
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Test motion (left out of the base)'), motionSel),
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Sensor setup (Table 3.2)'), setupSel),
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Method'), methodSel),
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Ground contacts (GCCMR)'), contactsSel),
    h('label', { class: 'bm-check' }, noise, ' sensor noise (Xsens MTx)'),
    h('div', { class: 'row rc-params' },
      h('label', {}, h('span', { class: 'hint' }, 'K '), kInput),
      h('label', {}, h('span', { class: 'hint' }, 'M '), mInput),
      h('label', {}, h('span', { class: 'hint' }, 'I '), iInput)),
    runBtn,
    h('p', { class: 'hint' }, 'Sensors are simulated on the test motion (virtual accelerometers at 25 Hz). Runs in this browser’s compute worker (Rust → WebAssembly).'));

  // ---- results
  const status = h('span', { class: 'hint an-status', id: 'rc-status', 'aria-live': 'polite' });
  const facts = h('div', { class: 'facts', id: 'rc-facts' }, 'Build a knowledge base from the database’s motions (or choose a stored one), pick a test motion, then reconstruct it.');
  const error = h('p', { class: 'error', id: 'rc-error', role: 'alert', hidden: true });
  const progressParts = progressRow('rc');
  const { el: progress, bar: progressBar } = progressParts;
  const cards = h('div', { class: 'an-cards', id: 'rc-cards' });
  const stage = h('div', { class: 'stage rc-stage', id: 'rc-stage' });
  const playBtn = h('button', { type: 'button', id: 'rc-play' }, 'Pause');
  const scrub = h('input', { type: 'range', id: 'rc-scrub', min: 0, max: 1, step: 0.001, value: 0, 'aria-label': 'time' });
  const timeOut = h('output', { id: 'rc-time', class: 'hint' });
  const key = (color, text) => swatch(hex(color), text);
  const legend = h('span', { class: 'an-legend', id: 'rc-legend' });
  const viewFig = h('figure', { class: 'an-plot rc-view' },
    h('figcaption', {}, h('span', {}, 'Poses'), legend),
    stage, h('div', { class: 'row rc-transport' }, playBtn, scrub, timeOut));
  const plotFig = h('figure', { class: 'an-plot rc-error-plot', id: 'rc-plot' },
    h('figcaption', {}, h('span', {}, 'Joint position error per frame (cm, root-aligned)'), h('span', { class: 'an-readout', id: 'rc-readout' })),
    h('div', { class: 'an-canvas' }));
  const results = h('div', { class: 'rc-results', id: 'rc-results', hidden: true }, viewFig, plotFig);
  const main = h('div', { class: 'analysis-main' },
    h('div', { class: 'an-head' }, h('div', { class: 'an-title' }, h('strong', {}, 'Full-body motion from wrist and trunk accelerometers')), status),
    facts, error, progress, cards, results);
  root.append(h('div', { class: 'analysis reconstruction' }, side, main));

  // ---- state
  let info = null; // reconstructionOptions
  let job = null;
  let result = null;
  let chart = null;
  let viewer = null;

  function showError(message) {
    error.textContent = message ?? '';
    error.hidden = !message;
  }

  const jobs = jobRow(progressParts, root, [buildBtn, runBtn, deleteBtn]);
  function startJob(kind, text) {
    job = jobs.start(kind, text);
    return job;
  }
  function endJob(mine) {
    if (!jobs.end(mine)) return;
    job = null;
    deleteBtn.disabled = !baseSel.value;
    runBtn.disabled = !baseSel.value || !motionSel.value;
  }

  function onProgress(p) {
    if (!job) return;
    if (p.stage === 'loading') {
      progressBar.max = p.total;
      progressBar.value = p.done;
      job.text = `reading take ${p.done + 1} of ${p.total} (${p.clip})`;
    } else if (p.stage === 'building') {
      progressBar.max = p.total;
      progressBar.value = p.done;
      job.text = `clip ${p.done} of ${p.total} at 25 Hz: poses, virtual sensors, contacts`;
    } else if (p.stage === 'saving') {
      progressBar.removeAttribute('value');
      job.text = 'storing the base in the database';
    } else if (p.stage === 'input') {
      progressBar.removeAttribute('value');
      job.text = 'simulating the sensors of the test motion';
    } else if (p.stage === 'kd-tree') {
      progressBar.removeAttribute('value');
      job.text = `building the kd-tree over ${p.frames.toLocaleString('en')} frames`;
    } else if (p.stage === 'reconstructing') {
      progressBar.max = p.total;
      progressBar.value = p.done;
      job.text = `${METHOD_NAMES[p.method] ?? p.method}: frame ${p.done} of ${p.total}`;
    }
    root.dataset.progress = String(progressBar.value ?? '');
  }

  // ---- bases and motions
  function showBases(list, select) {
    const keep = select ?? baseSel.value;
    baseSel.replaceChildren(...(list.length ? list.map((b) => h('option', { value: b.name, selected: b.name === keep }, `${b.name} · ${b.frames.toLocaleString('en')} frames`)) : [h('option', { value: '' }, 'none stored yet')]));
    describeBase(list);
    deleteBtn.disabled = !baseSel.value || Boolean(job);
    runBtn.disabled = !baseSel.value || !motionSel.value || Boolean(job);
  }
  function describeBase(list = info?.bases ?? []) {
    const b = list.find((x) => x.name === baseSel.value);
    baseInfo.replaceChildren(...(b ? [
      `${b.clips} clips${b.mirrored ? ' (mirrored copies included)' : ''} · ${b.frames.toLocaleString('en')} frames at ${b.rateHz} Hz · ${(b.bytes / 1e6).toFixed(1)} MB`, h('br'),
      `built ${b.created.slice(0, 16).replace('T', ' ')}${Number.isFinite(b.buildMs) ? ` in ${(b.buildMs / 1000).toFixed(1)} s` : ''}`,
      b.query ? h('div', {}, h('code', {}, b.query)) : null,
    ].filter(Boolean) : []));
    baseInfo.dataset.frames = b ? String(b.frames) : '';
  }
  baseSel.addEventListener('change', () => describeBase());

  async function loadOptions() {
    try {
      info = await reconstruction.options();
    } catch (err) {
      showError(err.message);
      return;
    }
    // A query or name the user has not changed follows the open database's default.
    if (!query.value || query.value === query.dataset.default) query.value = info.defaultQuery;
    if (!baseName.value || baseName.value === baseName.dataset.default) baseName.value = info.defaultName;
    query.dataset.default = info.defaultQuery;
    baseName.dataset.default = info.defaultName;
    const keep = Number(motionSel.value) || info.defaultMotionId;
    motionSel.replaceChildren(...(info.motions.length
      ? info.motions.map((m) => h('option', { value: String(m.id), selected: m.id === keep }, `${m.name} (${m.source ?? '—'}, ${(m.frames / m.rateHz).toFixed(1)} s)`))
      : [h('option', { value: '' }, 'no skeletal motions in this database')]));
    showBases(info.bases);
    root.dataset.loaded = 'true';
  }

  async function build() {
    showError('');
    const mine = startJob('build', 'selecting the motions');
    try {
      const out = await reconstruction.build({ query: query.value, name: baseName.value, mirror: mirror.checked, sites: sitesText.value.trim() || undefined },
        { signal: mine.controller.signal, terminateOnAbort: true, onProgress });
      info.bases = out.bases;
      showBases(out.bases, out.name);
      const skipped = out.skipped.length ? ` · ${plural(out.skipped.length, 'take')} skipped (another joint layout)` : '';
      const noSkel = out.skippedMotions ? ` · ${plural(out.skippedMotions, 'motion')} without a skeletal take` : '';
      status.textContent = `base “${out.name}”: ${out.takes} takes → ${out.clips} clips, ${out.frames.toLocaleString('en')} frames in ${(out.buildMs / 1000).toFixed(1)} s${skipped}${noSkel}`;
      if (out.skipped.length) console.info('fewimu reconstruction: skipped takes\n' + out.skipped.join('\n'));
    } catch (err) {
      if (err.name !== 'AbortError') showError(err.message);
      else status.textContent = 'build cancelled';
    } finally {
      endJob(mine);
    }
  }
  buildBtn.addEventListener('click', build);

  deleteBtn.addEventListener('click', async () => {
    if (!baseSel.value) return;
    showError('');
    try {
      const out = await reconstruction.remove({ name: baseSel.value });
      info.bases = out.bases;
      showBases(out.bases);
    } catch (err) {
      showError(err.message);
    }
  });

  function options() {
    const num = (el) => (el.value === '' ? null : Math.round(Number(el.value)));
    const o = { window: num(mInput), candidates: num(iInput) };
    const k = num(kInput);
    if (k !== null) o.k = k;
    return o;
  }

  async function reconstruct() {
    showError('');
    const methods = methodSel.value === 'both' ? ['olng', 'gccmr'] : [methodSel.value];
    const mine = startJob('run', 'loading the base');
    try {
      const out = await reconstruction.run({
        base: baseSel.value,
        motionId: Number(motionSel.value),
        setup: setupSel.value,
        methods,
        noise: noise.checked,
        contacts: contactsSel.value,
        options: options(),
      }, { signal: mine.controller.signal, terminateOnAbort: true, onProgress });
      result = out;
      endJob(mine);
      show(out);
    } catch (err) {
      endJob(mine);
      if (err.name !== 'AbortError') showError(err.message);
      else status.textContent = 'reconstruction cancelled';
    }
  }
  runBtn.addEventListener('click', reconstruct);
  motionSel.addEventListener('change', () => (runBtn.disabled = !baseSel.value || !motionSel.value || Boolean(job)));

  // ---- showing a result

  function show(r) {
    const methods = Object.keys(r.methods);
    facts.replaceChildren(...[
      h('strong', {}, r.name), ` · ${r.frames} frames at ${r.rateHz} Hz (${(r.frames / r.rateHz).toFixed(1)} s) · setup ${r.setup} · base “${r.base}” of ${r.baseFrames.toLocaleString('en')} frames`,
      r.leftOut ? ' (the test motion left out)' : ' (the test motion is not in it)',
      ` · K = ${r.k} · ${r.noise ? 'with sensor noise' : 'noise-free sensors'}`,
      r.contactsNote ? h('div', { class: 'warn' }, `contacts: ${r.contactsNote} — every frame unreliable, so GCCMR runs as OLNG`) : null,
    ].filter(Boolean));
    const list = [];
    for (const m of methods) {
      const x = r.methods[m];
      list.push(card(`rms-${m}`, `RMS ${METHOD_NAMES[m]}`, fmt(x.rmsCm, 1, ' cm'), { value: x.rmsCm, note: m === 'gccmr' ? `${plural(x.fallbacks, 'frame')} fell back to OLNG` : 'no contacts used', color: METHOD_COLORS[m] }));
    }
    const main = r.methods.gccmr ?? r.methods[methods[0]];
    const t = main.times;
    const per = (ms) => ms / Math.max(1, t.frames);
    const total = per(t.totalMs);
    list.push(card('kd-build', 'kd-tree build', fmt(r.kdBuildMs, 0, ' ms'), { value: r.kdBuildMs, note: `${r.baseFrames.toLocaleString('en')} frames` }));
    list.push(card('nn', 'NN search', fmt(per(t.nnMs), 2, ' ms'), { value: per(t.nnMs), note: `per frame, K = ${t.k}` }));
    list.push(card('graph', 'graph (OLNG)', fmt(per(t.graphMs), 2, ' ms'), { value: per(t.graphMs), note: `per frame, M = ${t.window}` }));
    list.push(card('synth', 'synthesis', fmt(per(t.synthMs), 2, ' ms'), { value: per(t.synthMs), note: `per frame, I = ${t.candidates}` }));
    list.push(card('fps', 'frames / s', fmt(1000 / total, 0), { value: 1000 / total, note: `${fmt(total, 1, ' ms')} per frame (${METHOD_NAMES[methods.includes('gccmr') ? 'gccmr' : methods[0]]}, one thread)` }));
    cards.replaceChildren(...list);

    legend.replaceChildren(key(METHOD_COLORS.truth, 'ground truth'), ...methods.map((m) => key(METHOD_COLORS[m], METHOD_NAMES[m])));
    results.hidden = false;
    viewer ??= createViewer();
    const motion = (name, fk, color) => ({ name, color, fk, parents: r.parents, names: r.names, frames: r.frames, rateHz: r.rateHz, syncFrame: 0 });
    viewer.setMotions([motion('ground truth', r.truth.fk, METHOD_COLORS.truth), ...methods.map((m) => motion(METHOD_NAMES[m], r.methods[m].fk, METHOD_COLORS[m]))]);
    viewer.setLayout('side');
    viewer.playing = true;
    playBtn.textContent = 'Pause';
    scrub.max = String(viewer.endS);
    drawChart();
    root.dataset.result = 'true';
    status.textContent = `reconstructed ${r.frames} frames`;
  }

  function createViewer() {
    const v = new SkeletonViewer(stage);
    v.onTime = (t) => {
      if (document.activeElement !== scrub) scrub.value = String(t);
      timeOut.value = `${t.toFixed(2)} s`;
      if (chart && !chart.over.matches(':hover')) {
        const left = chart.valToPos(t, 'x');
        if (Number.isFinite(left)) chart.setCursor({ left, top: 4 }, false);
      }
    };
    v.onEnded = () => (playBtn.textContent = 'Play');
    return v;
  }
  playBtn.addEventListener('click', () => {
    if (!viewer) return;
    viewer.playing = !viewer.playing;
    playBtn.textContent = viewer.playing ? 'Pause' : 'Play';
  });
  scrub.addEventListener('input', () => viewer?.seek(Number(scrub.value)));

  function drawChart() {
    chart?.destroy();
    chart = null;
    const r = result;
    if (!r || root.hidden) return;
    const methods = Object.keys(r.methods);
    const t = Float64Array.from({ length: r.frames }, (_, i) => i / r.rateHz);
    const canvas = plotFig.querySelector('.an-canvas');
    const width = Math.max(260, Math.floor(canvas.getBoundingClientRect().width || 420) - 4);
    chart = new uPlot({
      width,
      height: 300,
      legend: { show: false },
      cursor: { drag: { x: true, y: false }, points: { show: false } },
      scales: { x: { time: false }, y: { range: (u, min, max) => [0, Math.max(5, max * 1.08)] } },
      series: [{}, ...methods.map((m) => ({ label: METHOD_NAMES[m], stroke: hex(METHOD_COLORS[m]), width: 1.5 }))],
      axes: [
        { label: 'time (s)', stroke: '#93a4b5', grid: { stroke: '#233140' }, ticks: { stroke: '#233140' }, font: FONT, labelFont: FONT },
        { label: 'cm', stroke: '#93a4b5', grid: { stroke: '#233140' }, ticks: { stroke: '#233140' }, font: FONT, labelFont: FONT, size: 44 },
      ],
      hooks: {
        setCursor: [(u) => {
          const i = u.cursor.idx;
          const readout = plotFig.querySelector('#rc-readout');
          if (i == null) {
            readout.textContent = '';
            return;
          }
          readout.textContent = `${t[i].toFixed(2)} s · ${methods.map((m) => `${METHOD_NAMES[m]} ${fmt(r.methods[m].errorCm[i], 1, ' cm')}`).join(' · ')}`;
        }],
      },
    }, [t, ...methods.map((m) => r.methods[m].errorCm)], canvas);
    chart.over.addEventListener('click', () => {
      const i = chart.cursor.idx;
      if (i != null) viewer?.seek(t[i]);
    });
    plotFig.dataset.series = String(methods.length);
  }

  let resizeTimer = null;
  window.addEventListener('resize', () => {
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(() => result && drawChart(), 150);
  });
  window.addEventListener('fewimu:section', (e) => {
    const mine = e.detail === root.id;
    if (viewer && !mine) viewer.playing = false;
    if (mine && !job) loadOptions();
    if (mine && result && !chart) drawChart();
  });
  if (!root.hidden) loadOptions();
  return {
    reload: () => {
      info = null;
      return loadOptions();
    },
    get result() {
      return result;
    },
  };
}
