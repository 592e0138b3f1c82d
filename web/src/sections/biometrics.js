// Biometrics section: gender, height and age from single walking steps of one IMU
// (dissertation ch. 4). A recording comes from the open database (its IMU recordings;
// the actors table holds gender, height and age) or a file (any IMU text the Rust
// readers know, with a gyroscope). A model is trained in the compute worker on the
// database's recordings of the same sensor placement whose subjects have demographics
// (web/src/worker/biometrics.js), or loaded from a file (`fewimu biometrics train --out
// model.bin`, or saved here). Shown: the vertical acceleration with the detected steps
// (uPlot), the per-step estimates as a strip and a table, the recording's estimate with
// its confidence and agreement, and an evaluation panel — confusion matrix, the
// dissertation's metrics, RMSE for the regressions and feature-importance bars (Figs.
// 4.4–4.9). Everything runs on the device.
//
// The panels: biometrics-estimate.js (facts, notice, cards), biometrics-plots.js (the
// signal, the strip, the step table) and biometrics-eval.js (the evaluation); this
// module keeps the source, the model and the jobs, and hands the panels a small state
// object.
import { h, plural, progressRow, jobRow, dropFiles } from './ui.js';
import { BiometricsClient } from '../clients/biometrics.js';
import { PLACEMENTS, FEATURE_SETS } from './biometrics-names.js';
import { mountStepPlots } from './biometrics-plots.js';
import { mountEvaluation } from './biometrics-eval.js';
import { mountEstimate } from './biometrics-estimate.js';

/** The placement a file name suggests (`…_lb.txt`), else null. */
/** Fewer training subjects than this and the view says the model cannot generalise
 * (subject-wise estimates need many people; the dissertation's had 26). */
// = fewimu_biometrics::stats::MIN_TRAINING_SUBJECTS (the wasm's biometricsMinSubjects(); the
// evaluation panel reads it from the evaluation): fewer and the view says so.
const MIN_SUBJECTS = 20;

function placementOfName(name) {
  const m = /[_-](lb|lf|rf)(?:\.[a-z0-9]+)?$/i.exec(String(name ?? ''));
  return m ? m[1].toLowerCase() : /lower.?back|lumbar|trunk/i.test(String(name ?? '')) ? 'lb' : null;
}

export function mountBiometrics(root, bridge = window.fewimu?.bridge) {
  const biometrics = new BiometricsClient(bridge);
  // ---- source: the database or a file
  const modeDb = h('input', { type: 'radio', name: 'bm-mode', value: 'db', checked: true, id: 'bm-mode-db' });
  const modeFile = h('input', { type: 'radio', name: 'bm-mode', value: 'file', id: 'bm-mode-file' });
  const fileInput = h('input', { type: 'file', id: 'bm-file', hidden: true, accept: '.txt,.csv,.tsv,.dat,text/plain,text/csv' });
  const fileName = h('div', { class: 'an-chosen', id: 'bm-file-name' }, h('span', { class: 'hint' }, 'no recording chosen'));
  const zone = h('div', { class: 'drop-zone an-drop', id: 'bm-drop', tabindex: '0' },
    h('strong', {}, 'Drop a walking IMU recording'),
    h('span', { class: 'hint' }, 'acceleration and angular velocity (Xsens, Mobilise-D, any IMU CSV)'),
    h('span', { class: 'drop-actions' }, h('button', { type: 'button', onclick: () => fileInput.click() }, 'IMU file…')));
  const filePanel = h('div', { class: 'an-source', id: 'bm-file-panel', hidden: true }, zone, fileName, fileInput);
  const dbSelect = h('select', { id: 'bm-db-source', 'aria-label': 'IMU recording of the database' }, h('option', { value: '' }, 'loading the recordings…'));
  const dbInfo = h('p', { class: 'hint', id: 'bm-db-info' });
  const dbPanel = h('div', { class: 'an-source', id: 'bm-db-panel' },
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'IMU recording (subject · gender, height, age)'), dbSelect), dbInfo);
  const placementSel = h('select', { id: 'bm-placement', 'aria-label': 'sensor placement' },
    h('option', { value: 'auto' }, 'auto (from the recording)'), ...Object.entries(PLACEMENTS).map(([k, v]) => h('option', { value: k }, `${v} (${k})`)));

  // ---- model
  const featureSel = h('select', { id: 'bm-features', 'aria-label': 'feature set' }, ...Object.entries(FEATURE_SETS).map(([k, v]) => h('option', { value: k }, v)));
  const treesInput = h('input', { type: 'number', id: 'bm-trees', min: 1, max: 5000, step: 1, value: 400, 'aria-label': 'trees per forest' });
  const trainBtn = h('button', { type: 'button', class: 'primary', id: 'bm-train', title: 'five forests (gender; height and age classes; height and age values) on the database’s subjects with demographics' }, 'Train on the database');
  const leaveOut = h('input', { type: 'checkbox', id: 'bm-leave-out', disabled: true });
  const leaveOutLabel = h('label', { class: 'bm-check', title: 'train without this recording’s subject, so the estimate is a fair test' }, leaveOut, h('span', { id: 'bm-leave-out-text' }, ' leave this subject out'));
  const modelInput = h('input', { type: 'file', id: 'bm-model-file', hidden: true, accept: '.bin,.json,application/octet-stream,application/json' });
  const loadBtn = h('button', { type: 'button', id: 'bm-load-model', onclick: () => modelInput.click() }, 'Load model…');
  const saveBtn = h('button', { type: 'button', id: 'bm-save-model', disabled: true }, 'Save model');
  const modelInfo = h('div', { class: 'hint', id: 'bm-model-info' }, 'No model yet: train one on the database, or load a file from `fewimu biometrics train --out model.bin`.');
  const storedSel = h('select', { id: 'bm-stored', 'aria-label': 'model stored in the database' }, h('option', { value: '' }, 'none stored'));
  const storedField = h('label', { class: 'field', hidden: true }, h('span', { class: 'hint' }, 'Model stored in the database'), storedSel);
  let storedModels = [];
  const side = h('aside', { class: 'analysis-side' },
    h('h2', {}, 'Walking recording'),
    h('div', { class: 'row an-modes', role: 'radiogroup', 'aria-label': 'source' },
      h('label', {}, modeDb, ' database'), h('label', {}, modeFile, ' file')),
    dbPanel, filePanel,
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Sensor placement (selects the training recordings)'), placementSel),
    h('h2', {}, 'Model'),
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Features per step'), featureSel),
    h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Trees per forest (7 features per split)'), treesInput),
    storedField,
    trainBtn, leaveOutLabel,
    h('div', { class: 'row bm-model-buttons' }, loadBtn, saveBtn), modelInput,
    modelInfo,
    h('p', { class: 'hint' }, 'Runs in this browser’s compute worker (Rust → WebAssembly); nothing leaves the device.'));

  // ---- results
  const title = h('div', { class: 'an-title' }, h('strong', {}, 'Gender, height and age from single walking steps'));
  const status = h('span', { class: 'hint an-status', id: 'bm-status', 'aria-live': 'polite' });
  const facts = h('div', { class: 'facts', id: 'bm-facts' }, 'Choose a walking recording of the database (or a file); then train a model on the database’s subjects, or load one.');
  const error = h('p', { class: 'error', id: 'bm-error', role: 'alert', hidden: true });
  const progressParts = progressRow('bm');
  const { el: progress, bar: progressBar } = progressParts;
  // What the panels read of this view, and call in it.
  const st = {
    root,
    status,
    get result() {
      return result;
    },
    startJob,
    endJob,
    onProgress,
    showError,
    facts,
    leaveOut,
    get model() {
      return model;
    },
    dropModel() {
      model = null;
      describeModel(null);
    },
  };
  const plotPanel = mountStepPlots(st);
  const evalPanel = mountEvaluation(st, bridge);
  const evRun = evalPanel.run;
  const shown = mountEstimate(st);

  const main = h('div', { class: 'analysis-main' }, h('div', { class: 'an-head' }, title, status), facts, error, progress, shown.notice, shown.estimate, plotPanel.el, evalPanel.el);
  root.append(h('div', { class: 'analysis biometrics' }, side, main));

  // ---- state
  /** @type {{kind: 'file', file: File} | {kind: 'db', table: string, id: number} | null} */
  let source = null;
  let lastFile = null;
  let list = [];
  let sourcesLoaded = false;
  let result = null;
  let model = null;
  let view = null; // the controller of the recording's analysis
  let job = null; // {controller, kind} of a training or an evaluation

  const mode = () => (modeDb.checked ? 'db' : 'file');
  const sourceMeta = () => (source?.kind === 'db' ? list.find((s) => s.table === source.table && s.id === source.id) ?? null : null);
  function placement() {
    if (placementSel.value !== 'auto') return placementSel.value;
    return result?.placement ?? sourceMeta()?.placement ?? (source?.kind === 'file' ? placementOfName(source.file.name) : null) ?? 'lb';
  }

  function showError(el, message) {
    el.textContent = message;
    el.hidden = !message;
  }

  // ---- long jobs: progress, elapsed time, cancel
  const jobs = jobRow(progressParts, root, [trainBtn, evRun, loadBtn]);
  function startJob(kind, text) {
    job = jobs.start(kind, text);
    return job;
  }
  function onProgress(p) {
    if (!job) return;
    if (p.stage === 'features') {
      progressBar.max = p.total;
      progressBar.value = p.done;
      job.text = `step features of the training recordings: ${p.done + 1} of ${p.total} (${p.path})`;
    } else if (p.stage === 'training') {
      progressBar.removeAttribute('value');
      job.text = `training 5 forests × ${p.trees} trees on ${p.steps.toLocaleString('en')} steps of ${p.subjects} subjects (${p.featureSet})`;
    } else if (p.stage === 'evaluating') {
      progressBar.removeAttribute('value');
      job.text = `${p.validation === 'subject' ? 'leave-one-subject-out' : '10-fold'} ${p.task}: forests of ${p.trees} trees on ${p.steps.toLocaleString('en')} steps of ${p.subjects} subjects`;
    }
  }
  function endJob(mine) {
    if (!jobs.end(mine)) return;
    job = null;
  }

  // ---- the model
  function describeModel(m) {
    if (!m) {
      modelInfo.replaceChildren('No model yet: train one on the database, or load a file from ', h('code', {}, 'fewimu biometrics train --out model.bin'), '.');
      saveBtn.disabled = true;
      return;
    }
    const trained = m.tasks.filter((t) => t.trained).map((t) => t.name);
    const untrained = m.tasks.filter((t) => !t.trained).map((t) => t.name);
    modelInfo.replaceChildren(...[
      h('strong', {}, m.origin === 'file' ? `Loaded: ${m.fileName}` : m.origin === 'stored' ? `Stored in the database: ${m.fileName}` : 'Trained here'), h('br'),
      m.synthesized ? h('div', { class: 'warn', id: 'bm-synthetic' }, 'trained on synthesized subjects: a demonstration, not an estimate of a real person') : null,
      m.trainedSubjects < MIN_SUBJECTS ? h('div', { class: 'warn', id: 'bm-few-subjects' }, `trained on ${plural(m.trainedSubjects, 'subject')}: a model needs ${MIN_SUBJECTS} or more to generalise to people it has not seen`) : null,
      `${PLACEMENTS[m.sensor] ?? m.sensor} · ${FEATURE_SETS[m.featureSet] ?? m.featureSet} · ${m.rateHz} Hz · ${m.trees} trees`, h('br'),
      `${m.trainedSteps.toLocaleString('en')} steps of ${m.trainedSubjects} subjects`,
      m.leftOut ? h('span', {}, h('br'), `without ${m.leftOut.name}`) : null,
      untrained.length ? h('div', { class: 'warn' }, `not trained (one class or no values): ${untrained.join(', ')}`) : null,
      h('span', { class: 'bm-tasks' }, h('br'), `tasks: ${trained.join(', ')}`),
      m.skipped?.length ? h('details', {}, h('summary', {}, `${plural(m.skipped.length, 'recording')} not used`), ...m.skipped.map((s) => h('div', {}, s))) : null,
    ].filter(Boolean));
    modelInfo.dataset.subjects = String(m.trainedSubjects);
    saveBtn.disabled = false;
  }

  async function train({ leave = leaveOut.checked } = {}) {
    const actor = result?.actor ?? sourceMeta()?.actor ?? null;
    const trees = Math.round(Number(treesInput.value));
    const mine = startJob('train', 'reading the training recordings');
    showError(error, '');
    try {
      const info = await biometrics.train({
        placement: placement(),
        rateHz: result?.rateHz ?? sourceMeta()?.rateHz,
        featureSet: featureSel.value,
        trees,
        seed: 0,
        leaveOut: leave && actor ? actor.id : null,
      }, { signal: mine.controller.signal, terminateOnAbort: true, onProgress });
      model = info;
      describeModel(model);
      status.textContent = `model trained in ${((performance.now() - mine.t0) / 1000).toFixed(1)} s`;
      endJob(mine);
      if (source) await analyse();
    } catch (err) {
      endJob(mine);
      if (err.name === 'AbortError') {
        status.textContent = 'training cancelled';
        model = null;
        describeModel(null);
        return;
      }
      showError(error, err.message);
    }
  }
  trainBtn.addEventListener('click', () => train());
  leaveOut.addEventListener('change', () => model?.origin === 'trained' && train());
  shown.noticeBtn.addEventListener('click', () => {
    leaveOut.checked = true;
    train({ leave: true });
  });

  modelInput.addEventListener('change', async () => {
    const file = modelInput.files[0];
    modelInput.value = '';
    if (!file) return;
    showError(error, '');
    try {
      const bytes = new Uint8Array(await file.arrayBuffer());
      model = await biometrics.loadModel({ bytes, name: file.name }, { transfer: [bytes.buffer] });
      describeModel(model);
      status.textContent = `model ${file.name} loaded`;
      if (source) await analyse();
    } catch (err) {
      showError(error, err.message);
    }
  });

  async function loadStored(name) {
    showError(error, '');
    try {
      model = await biometrics.loadStored({ name });
      describeModel(model);
      status.textContent = `model “${name}” loaded from the database`;
      if (source) await analyse();
    } catch (err) {
      showError(error, err.message);
    }
  }
  storedSel.addEventListener('change', () => storedSel.value && loadStored(storedSel.value));

  /** The stored models; with no model yet, the first of the chosen placement is loaded and
   * a recording of a subject it was not trained on is offered (the guided first run). */
  async function loadStoredModels() {
    try {
      storedModels = await biometrics.storedModels();
    } catch (err) {
      storedModels = [];
      showError(error, `the stored models could not be listed: ${err.message}`);
    }
    storedField.hidden = !storedModels.length;
    storedSel.replaceChildren(h('option', { value: '' }, storedModels.length ? '— choose —' : 'none stored'),
      ...storedModels.map((m) => h('option', { value: m.name }, `${m.name} · ${PLACEMENTS[m.placement] ?? m.placement} · ${m.trainedSubjects} subjects${m.synthesized ? ' · synthetic' : ''}`)));
    root.dataset.storedModels = String(storedModels.length);
    const first = storedModels.find((m) => m.placement === placement()) ?? storedModels[0];
    if (!model && first) {
      storedSel.value = first.name;
      await loadStored(first.name);
    }
    offerFirstRun();
  }

  /** With a model and no recording chosen: one click estimates a subject the model has not seen. */
  function offerFirstRun() {
    if (source || !model || !list.length) return;
    const seen = new Set(model.subjectNames ?? []);
    const pick = list.find((s) => s.placement === model.sensor && s.gyroscope && s.actor && !seen.has(s.actor.name))
      ?? list.find((s) => s.placement === model.sensor && s.gyroscope);
    if (!pick) return;
    const btn = h('button', { type: 'button', class: 'primary', id: 'bm-first-run' }, `Estimate ${pick.actor?.name ?? pick.motion}`);
    btn.addEventListener('click', () => {
      modeDb.checked = true;
      dbSelect.value = `${pick.table}:${pick.id}`;
      chooseDb();
      analyse();
    });
    facts.replaceChildren(h('span', {}, `The model “${model.fileName ?? 'trained here'}” is ready. `),
      seen.has(pick.actor?.name) ? 'Every subject here was trained on; ' : `${pick.actor?.name ?? pick.motion} was not among its training subjects: `, btn);
  }

  saveBtn.addEventListener('click', async () => {
    if (!model) return;
    try {
      const bytes = await biometrics.modelBytes({ modelId: model.modelId });
      const url = URL.createObjectURL(new Blob([bytes], { type: 'application/octet-stream' }));
      const a = h('a', { href: url, download: `fewimu-biometrics-${model.sensor}-${model.featureSet}.bin` });
      document.body.append(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(url), 10_000);
    } catch (err) {
      showError(error, err.message);
    }
  });

  // ---- the recording
  async function analyse() {
    if (!source) return;
    view?.abort();
    const mine = (view = new AbortController());
    showError(error, '');
    root.dataset.state = 'busy';
    status.textContent = model ? 'estimating…' : 'finding the steps…';
    try {
      const payload = { modelId: model?.modelId ?? null };
      const transfer = [];
      if (source.kind === 'file') {
        const bytes = new Uint8Array(await source.file.arrayBuffer());
        transfer.push(bytes.buffer);
        payload.source = { kind: 'file', bytes, name: source.file.name };
      } else payload.source = { kind: 'db', table: source.table, id: source.id };
      const t0 = performance.now();
      const out = await biometrics.analyse(payload, { signal: mine.signal, transfer });
      if (mine !== view) return;
      result = out;
      result.elapsedMs = performance.now() - t0;
      status.textContent = `${result.stepCount} steps${result.prediction ? ' estimated' : ''} in ${result.elapsedMs.toFixed(0)} ms`;
      showResult();
      root.dataset.state = 'ready';
    } catch (err) {
      if (err.name === 'AbortError' || mine !== view) return;
      if (err.name === 'ModelMissingError') {
        model = null;
        describeModel(null);
      }
      result = null;
      status.textContent = '';
      const what = source.kind === 'file' ? source.file.name : dbSelect.selectedOptions[0]?.textContent;
      facts.replaceChildren(...(what ? [h('code', {}, what), ' · could not be analysed'] : []));
      plotPanel.hide();
      shown.clear();
      showError(error, err.message);
      root.dataset.state = 'error';
    }
  }

  function showResult() {
    const r = result;
    shown.show(r);
    plotPanel.show(r);
  }

  // ---- choosing a recording
  function setFile(file) {
    lastFile = file;
    source = file ? { kind: 'file', file } : null;
    if (file) fileName.replaceChildren(h('code', {}, file.name), h('span', { class: 'hint' }, ` ${(file.size / 1024).toFixed(0)} KiB`));
    else fileName.replaceChildren(h('span', { class: 'hint' }, 'no recording chosen'));
  }
  function take(files) {
    const file = files.find((f) => !/\.(json|bin)$/i.test(f.name)) ?? files[0];
    if (!file) return;
    setFile(file);
    if (mode() === 'file') analyse();
  }
  fileInput.addEventListener('change', () => {
    const files = [...fileInput.files];
    fileInput.value = '';
    take(files);
  });
  dropFiles(zone, fileInput, take);

  function optionText(s) {
    const a = s.actor;
    const who = a ? ` · ${a.name}${a.gender || a.heightCm || a.ageYears ? ` (${[a.gender ?? '?', a.heightCm ? `${a.heightCm} cm` : '? cm', a.ageYears ? `${a.ageYears} y` : '? y'].join(', ')})` : ''}` : '';
    return `${s.path || s.motion}${who} · ${s.frames} @ ${Number(s.rateHz.toFixed(2))} Hz${s.gyroscope ? '' : ' · no gyroscope'}`;
  }

  async function loadSources() {
    try {
      list = await biometrics.sources();
      sourcesLoaded = true;
      const was = dbSelect.value;
      const groups = new Map();
      for (const s of list) {
        const key = PLACEMENTS[s.placement] ?? 'other placements';
        if (!groups.has(key)) groups.set(key, []);
        groups.get(key).push(h('option', { value: `${s.table}:${s.id}`, disabled: !s.gyroscope, title: s.motion }, optionText(s)));
      }
      const order = [...Object.values(PLACEMENTS), 'other placements'];
      dbSelect.replaceChildren(h('option', { value: '' }, list.length ? 'choose a recording…' : 'no IMU recordings in this database'),
        ...order.filter((k) => groups.has(k)).map((k) => h('optgroup', { label: k }, ...groups.get(k))));
      if ([...dbSelect.options].some((o) => o.value === was)) dbSelect.value = was;
      const labelled = list.filter((s) => s.actor && (s.actor.gender || s.actor.heightCm || s.actor.ageYears));
      const subjects = new Set(labelled.map((s) => s.actor.id)).size;
      dbInfo.textContent = `${plural(list.length, 'IMU recording')} in the open database; ${labelled.length} of them of ${plural(subjects, 'subject')} with gender, height or age to train on.`;
    } catch (err) {
      dbInfo.textContent = `the recordings could not be listed: ${err.message}`;
    }
    await loadStoredModels();
  }
  function chooseDb() {
    const [table, id] = dbSelect.value.split(':');
    source = table ? { kind: 'db', table, id: Number(id) } : null;
    const meta = sourceMeta();
    if (meta?.placement && PLACEMENTS[meta.placement]) evalPanel.setPlacement(meta.placement);
  }
  dbSelect.addEventListener('change', () => {
    chooseDb();
    leaveOut.checked = false;
    analyse();
  });
  for (const radio of [modeFile, modeDb]) {
    radio.addEventListener('change', () => {
      filePanel.hidden = mode() !== 'file';
      dbPanel.hidden = mode() !== 'db';
      if (mode() === 'db') chooseDb();
      else source = lastFile ? { kind: 'file', file: lastFile } : null;
      if (source) analyse();
    });
  }
  placementSel.addEventListener('change', () => {
    if (PLACEMENTS[placementSel.value]) evalPanel.setPlacement(placementSel.value);
  });

  // ---- the section's life
  window.addEventListener('fewimu:database', () => {
    sourcesLoaded = false;
    model = null;
    source = null;
    describeModel(null);
    if (!root.hidden) loadSources();
  });
  window.addEventListener('fewimu:section', (e) => {
    if (e.detail !== 'biometrics') return;
    if (!sourcesLoaded) loadSources();
    if (result) plotPanel.draw();
  });
  if (!root.hidden) loadSources();
  plotPanel.observe(main);

  return {
    analyse,
    train,
    evaluate: () => evalPanel.evaluate(),
    take,
    redraw: () => plotPanel.draw(),
    get result() {
      return result;
    },
    get model() {
      return model;
    },
    get charts() {
      return plotPanel.charts;
    },
    get featureNames() {
      return evalPanel.featureNames;
    },
  };
}
