// Analysis section: ground contacts from one lower-trunk IMU (dissertation §3.3). A
// recording comes from a file (any IMU text the Rust readers know; optionally a Voisard
// `<s>-<t>.json` label file as ground truth) or from the open database's IMU recordings.
// The worker runs the wasm detector (web/src/worker/contacts.js); this page only draws,
// with uPlot: the input signal, the reassigned spectrogram as points coloured by
// intensity (Fig. 3.3) and per-foot contact states as patches — black on the ground,
// white in the air, grey unreliable (Fig. 3.5) — under the ground truth's when there is
// one, plus a summary computed in Rust. The three plots share the time axis: drag to
// zoom any of them, double-click to see everything again.
import { h, fmt, plural, card, dropFiles } from './ui.js';
import { ContactsClient } from '../clients/contacts.js';
import { mountContactPlots } from './analysis-plots.js';

const AXES = {
  auto: { label: 'auto (by format)', axis: 'auto' },
  xsens: { label: 'Xsens MTw on the lower back (−z)', axis: [0, 0, -1] },
  mobilised: { label: 'Mobilise-D (+z)', axis: [0, 0, 1] },
  custom: { label: 'custom…', axis: null },
};
const FLOORS = [-10, -20, -30, -40];

const axisText = (a) => `[${a.map((v) => String(v).replace('-', '−')).join(', ')}]`;

export function mountAnalysis(root, bridge = window.fewimu?.bridge) {
  const contacts = new ContactsClient(bridge);
  // ---- source: a file or the database
  const modeFile = h('input', { type: 'radio', name: 'an-mode', value: 'file', checked: true, id: 'an-mode-file' });
  const modeDb = h('input', { type: 'radio', name: 'an-mode', value: 'db', id: 'an-mode-db' });
  const fileInput = h('input', { type: 'file', id: 'an-file', hidden: true, accept: '.txt,.csv,.tsv,.dat,text/plain,text/csv' });
  const labelsInput = h('input', { type: 'file', id: 'an-labels', hidden: true, accept: '.json,application/json' });
  const fileName = h('div', { class: 'an-chosen', id: 'an-file-name' }, h('span', { class: 'hint' }, 'no recording chosen'));
  const labelsName = h('div', { class: 'an-chosen', id: 'an-labels-name' }, h('span', { class: 'hint' }, 'no ground truth'));
  const zone = h('div', { class: 'drop-zone an-drop', id: 'an-drop', tabindex: '0' },
    h('strong', {}, 'Drop a lower-trunk IMU file'),
    h('span', { class: 'hint' }, 'and, optionally, its Voisard labels (.json)'),
    h('span', { class: 'drop-actions' },
      h('button', { type: 'button', onclick: () => fileInput.click() }, 'IMU file…'),
      h('button', { type: 'button', onclick: () => labelsInput.click() }, 'Labels…')));
  const filePanel = h('div', { class: 'an-source', id: 'an-file-panel' }, zone, fileName, labelsName, fileInput, labelsInput);
  const dbSelect = h('select', { id: 'an-db-source', 'aria-label': 'IMU recording of the database' });
  const dbInfo = h('p', { class: 'hint', id: 'an-db-info' });
  const dbPanel = h('div', { class: 'an-source', id: 'an-db-panel', hidden: true },
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'IMU recording (sensor)'), dbSelect), dbInfo);

  // ---- detector
  const methodSel = h('select', { id: 'an-method', 'aria-label': 'method' },
    h('option', { value: 'gait', title: 'heel-strike transients, left/right from the sway (the default)' }, 'step detector'),
    h('option', { value: 'causal', title: 'the live detector: every frame final 0.23 s after it, toe-offs detected' }, 'causal (live)'),
    h('option', { value: 'dissertation', title: 'cycles from the clusters of the reassigned spectrogram, left/right from the yaw rate' }, 'dissertation §3.3'));
  const axisSel = h('select', { id: 'an-axis', 'aria-label': 'forward axis' }, ...Object.entries(AXES).map(([k, v]) => h('option', { value: k }, v.label)));
  const custom = ['x', 'y', 'z'].map((c, i) => h('input', { type: 'number', step: 'any', value: i === 2 ? 1 : 0, id: `an-axis-${c}`, 'aria-label': `forward axis ${c}` }));
  const customRow = h('div', { class: 'row an-custom', hidden: true }, ...custom.flatMap((el, i) => [h('span', { class: 'hint' }, 'xyz'[i]), el]));
  const floorSel = h('select', { id: 'an-floor', 'aria-label': 'spectrogram floor' }, ...FLOORS.map((f) => h('option', { value: f, selected: f === -20 }, `${f} dB`)));
  const side = h('aside', { class: 'analysis-side' },
    h('h2', {}, 'Trunk recording'),
    h('div', { class: 'row an-modes', role: 'radiogroup', 'aria-label': 'source' },
      h('label', {}, modeFile, ' file'), h('label', {}, modeDb, ' database')),
    filePanel, dbPanel,
    h('h2', {}, 'Contact detector'),
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Method'), methodSel),
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Forward axis of the sensor'), axisSel),
    customRow,
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Spectrogram floor (below the strongest point)'), floorSel),
    h('p', { class: 'hint' }, 'Runs in this browser’s compute worker (Rust → WebAssembly); nothing leaves the device.'));

  // ---- results
  const title = h('div', { class: 'an-title', id: 'an-title' }, h('strong', {}, 'Ground contacts from one lower-trunk IMU'));
  const facts = h('div', { class: 'facts', id: 'an-facts' }, 'Choose a recording: a file (Xsens, Mobilise-D, GENEActiv or any IMU CSV with a gyroscope) or an IMU recording of the open database.');
  const status = h('span', { class: 'hint an-status', id: 'an-status', 'aria-live': 'polite' });
  const error = h('p', { class: 'error', id: 'an-error', role: 'alert', hidden: true });
  const cards = h('div', { class: 'an-cards', id: 'an-summary' });
  // What the plots read of this view.
  const st = {
    root,
    get result() {
      return result;
    },
  };
  const plotPanel = mountContactPlots(st);
  const main = h('div', { class: 'analysis-main' }, h('div', { class: 'an-head' }, title, status), facts, error, cards, plotPanel.el);
  root.append(h('div', { class: 'analysis' }, side, main));

  // ---- state
  /** @type {{kind: 'file', file: File} | {kind: 'db', table: string, id: number} | null} */
  let source = null;
  /** @type {File | null} */
  let labels = null;
  let result = null;
  let controller = null;
  let sourcesLoaded = false;

  const mode = () => (modeDb.checked ? 'db' : 'file');

  function forwardAxis() {
    const key = axisSel.value;
    if (key !== 'custom') return AXES[key].axis;
    const v = custom.map((el) => Number(el.value));
    if (!v.every(Number.isFinite) || Math.hypot(...v) === 0) throw new Error('the custom forward axis needs three numbers, not all zero');
    return v;
  }

  function showError(message) {
    const what = source?.kind === 'file' ? source.file.name : source ? dbSelect.selectedOptions[0]?.textContent : null;
    facts.replaceChildren(...(what ? [h('code', {}, what), ' · could not be analysed'] : []));
    error.textContent = message;
    error.hidden = false;
    plotPanel.hide();
    cards.replaceChildren();
    root.dataset.state = 'error';
  }

  function chosen(el, file, what, clear) {
    if (!file) {
      el.replaceChildren(h('span', { class: 'hint' }, what));
      return;
    }
    const remove = clear ? h('button', { type: 'button', class: 'an-clear', title: 'Remove', 'aria-label': `remove ${file.name}`, onclick: clear }, '×') : null;
    el.replaceChildren(...[h('code', {}, file.name), h('span', { class: 'hint' }, ` ${(file.size / 1024).toFixed(0)} KiB`), remove].filter(Boolean));
  }

  function labelsWarning() {
    if (!labels || source?.kind !== 'file') return null;
    const trial = /^(\d+-\d+)_/.exec(source.file.name)?.[1];
    const lab = /^(\d+-\d+)\.json$/i.exec(labels.name)?.[1];
    return trial && lab && trial !== lab ? `the labels ${labels.name} are of trial ${lab}, the recording of trial ${trial}` : null;
  }

  /** Runs the worker on the chosen recording; a newer run cancels an older one still queued. */
  async function run() {
    if (!source) return;
    controller?.abort();
    const mine = (controller = new AbortController());
    error.hidden = true;
    error.textContent = '';
    root.dataset.state = 'busy';
    status.textContent = 'analysing…';
    try {
      const payload = { method: methodSel.value, forwardAxis: forwardAxis(), floorDb: Number(floorSel.value) };
      const transfer = [];
      if (source.kind === 'file') {
        const bytes = new Uint8Array(await source.file.arrayBuffer());
        transfer.push(bytes.buffer);
        payload.source = { kind: 'file', bytes, name: source.file.name };
      } else payload.source = { kind: 'db', table: source.table, id: source.id };
      if (labels) payload.labels = { text: await labels.text(), name: labels.name };
      const t0 = performance.now();
      const out = await contacts.analyse(payload, { signal: mine.signal, transfer });
      if (mine !== controller || !out) return;
      result = out;
      result.elapsedMs = performance.now() - t0;
      result.labelsWarning = labelsWarning();
      status.textContent = `${result.frames.toLocaleString('en')} samples in ${result.elapsedMs.toFixed(0)} ms`;
      showResult();
      root.dataset.state = 'ready';
    } catch (err) {
      if (err.name === 'AbortError' || mine !== controller) return;
      status.textContent = '';
      showError(err.message);
    }
  }

  // ---- summary
  function showSummary(r) {
    const s = r.summary;
    const m = s.metrics;
    const list = [
      card('steps', 'steps', String(s.steps), { value: s.steps, note: `${r.stepFoot.filter((f) => f === 0).length} left · ${r.stepFoot.filter((f) => f === 1).length} right` }),
      card('cadence', 'cadence', fmt(s.cadenceStepsPerMin, 1), { value: s.cadenceStepsPerMin, note: 'steps/min while walking' }),
      card('reliable', 'reliable', fmt(s.reliablePct, 1, ' %'), { value: s.reliablePct, note: 'both feet known' }),
    ];
    if (m) {
      list.push(
        card('f1-100', 'IC F1 ±0.1 s', fmt(m.icF1_100ms, 3), { value: m.icF1_100ms, note: `precision ${fmt(m.icPrecision_100ms, 3)} · recall ${fmt(m.icRecall_100ms, 3)}` }),
        card('f1-500', 'IC F1 ±0.5 s', fmt(m.icF1_500ms, 3), { value: m.icF1_500ms, note: `${m.detected} detected · ${m.reference} in the truth` }),
        card('lr', 'left / right', fmt(m.lrClassifiedPct, 1, ' %'), { value: m.lrClassifiedPct, note: `median |Δt| ${fmt(m.medianTimingErrorS * 1000, 0, ' ms')}` }),
        card('frames', 'frames L / R %', `${fmt(m.leftFramesPct, 1)} / ${fmt(m.rightFramesPct, 1)}`, { value: `${m.leftFramesPct}/${m.rightFramesPct}`, note: 'frames right in the trial' }),
      );
    }
    cards.replaceChildren(...list);
    cards.classList.toggle('with-truth', Boolean(m));
  }

  function showFacts(r) {
    const parts = [
      h('code', {}, r.name), r.format, `${Number(r.rateHz.toFixed(2))} Hz`, `${r.durationS.toFixed(2)} s`,
      `${r.frames.toLocaleString('en')} samples`,
      r.filledValues ? `${r.missingSamples ? `${r.missingSamples.toLocaleString('en')} samples lost in transmission, ` : ''}${r.filledValues.toLocaleString('en')} values interpolated` : 'no gaps',
      `forward ${axisText(r.forwardAxis)}${axisSel.value === 'auto' ? ' (auto)' : ''}`,
      { gait: 'step detector', causal: 'causal (live) detector, final after 0.23 s', dissertation: 'dissertation method' }[r.method] ?? r.method,
    ];
    if (r.truth) parts.push(h('span', { class: 'badge real' }, `ground truth: ${r.truth.name}`));
    if (r.signal.decimated > 1) parts.push(`input drawn as a min/max envelope of ${r.signal.decimated} samples`);
    facts.replaceChildren(...parts.flatMap((p, i) => (i ? [' · ', p] : [p])));
    for (const w of [...(r.warnings ?? []), r.labelsWarning].filter(Boolean)) facts.append(h('div', { class: 'warn' }, w));
  }

  function showResult() {
    const r = result;
    showFacts(r);
    showSummary(r);
    plotPanel.show(r);
  }

  // ---- choosing
  /** The file chosen last, kept while the database is the source. */
  let lastFile = null;
  function setFile(file) {
    lastFile = file;
    source = file ? { kind: 'file', file } : null;
    chosen(fileName, file, 'no recording chosen');
  }
  function setLabels(file) {
    labels = file;
    chosen(labelsName, file, 'no ground truth', () => {
      setLabels(null);
      run();
    });
  }
  /** Files picked or dropped: a .json is the labels, anything else the recording. */
  function take(files) {
    const json = files.find((f) => /\.json$/i.test(f.name));
    const imu = files.find((f) => !/\.json$/i.test(f.name));
    if (imu) {
      setFile(imu);
      if (!json) setLabels(null);
    }
    if (json) setLabels(json);
    if (mode() === 'file') run();
  }
  fileInput.addEventListener('change', () => {
    const files = [...fileInput.files];
    fileInput.value = '';
    take(files);
  });
  labelsInput.addEventListener('change', () => {
    const files = [...labelsInput.files];
    labelsInput.value = '';
    if (files[0]) setLabels(files[0]);
    run();
  });
  dropFiles(zone, fileInput, take);

  let sourceList = [];
  /** With nothing analysed yet: one click analyses a lower-trunk recording of the open
   * database (the demo image has some), instead of an empty panel. */
  async function offerFirstRun() {
    if (result || source) return;
    if (!sourcesLoaded) await loadSources();
    // The longest (the detector wants several steps).
    const pick = sourceList.filter((s) => s.joint === 'lowerback' && s.gyroscope).sort((a, b) => b.frames - a.frames)[0];
    if (!pick || result || source) return;
    const btn = h('button', { type: 'button', class: 'primary', id: 'an-first-run' }, `Analyse ${pick.path || pick.motion}`);
    btn.addEventListener('click', () => {
      modeDb.checked = true;
      filePanel.hidden = true;
      dbPanel.hidden = false;
      dbSelect.value = `${pick.table}:${pick.id}`;
      source = { kind: 'db', table: pick.table, id: pick.id };
      run();
    });
    facts.replaceChildren('Drop a recording here, or try one of the open database: a lower-trunk sensor of ', h('em', {}, pick.motion), ' ', btn);
  }

  async function loadSources() {
    try {
      const list = await contacts.sources();
      sourceList = list;
      sourcesLoaded = true;
      const was = dbSelect.value;
      const groups = new Map();
      for (const s of list) {
        const key = s.table === 'xsens_file' ? 'Xsens' : 'other IMUs';
        if (!groups.has(key)) groups.set(key, []);
        const where = [s.sensor, s.joint && s.joint !== s.sensor ? s.joint : ''].filter(Boolean).join(', ');
        groups.get(key).push(h('option', { value: `${s.table}:${s.id}`, disabled: !s.gyroscope, title: `${s.motion}${s.actors ? ` (${s.actors})` : ''}${s.gyroscope ? '' : ': no gyroscope'}` },
          `${s.path || s.motion}${where ? ` · ${where}` : ''} · ${s.frames} @ ${Number(s.rateHz.toFixed(2))} Hz${s.gyroscope ? '' : ' · no gyroscope'}`));
      }
      dbSelect.replaceChildren(h('option', { value: '' }, list.length ? 'choose a recording…' : 'no IMU recordings in this database'),
        ...[...groups].map(([label, options]) => h('optgroup', { label }, ...options)));
      if ([...dbSelect.options].some((o) => o.value === was)) dbSelect.value = was;
      dbInfo.textContent = `${plural(list.length, 'IMU recording')} in the open database (Library tab); lower-back sensors suit the detector.`;
    } catch (err) {
      dbInfo.textContent = `the recordings could not be listed: ${err.message}`;
    }
  }
  dbSelect.addEventListener('change', () => {
    const [table, id] = dbSelect.value.split(':');
    source = table ? { kind: 'db', table, id: Number(id) } : null;
    run();
  });
  for (const radio of [modeFile, modeDb]) {
    radio.addEventListener('change', () => {
      filePanel.hidden = mode() !== 'file';
      dbPanel.hidden = mode() !== 'db';
      if (mode() === 'db') {
        if (!sourcesLoaded) loadSources();
        const [table, id] = dbSelect.value.split(':');
        source = table ? { kind: 'db', table, id: Number(id) } : null;
      } else source = lastFile ? { kind: 'file', file: lastFile } : null;
      if (source) run();
    });
  }
  axisSel.addEventListener('change', () => {
    customRow.hidden = axisSel.value !== 'custom';
    run();
  });
  for (const el of custom) el.addEventListener('change', () => run());
  methodSel.addEventListener('change', () => run());
  floorSel.addEventListener('change', () => run());
  window.addEventListener('fewimu:database', () => {
    sourcesLoaded = false;
    if (mode() === 'db') loadSources();
    if (!root.hidden) offerFirstRun();
  });
  window.addEventListener('fewimu:section', (e) => {
    if (e.detail !== 'analysis') return;
    if (result) plotPanel.draw();
    else offerFirstRun();
  });
  if (!root.hidden) offerFirstRun();
  plotPanel.observe(main);

  return {
    run,
    take,
    redraw: () => plotPanel.draw(),
    get result() {
      return result;
    },
    get charts() {
      return plotPanel.charts;
    },
  };
}
