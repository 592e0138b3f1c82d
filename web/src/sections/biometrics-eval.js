// Biometrics view, the evaluation panel: one task cross-validated on the database's
// recordings of one placement (the dissertation's §4.3): the metrics, the confusion
// matrix or the RMSE per group, and the feature importances (Figs. 4.4–4.9).
import { h, card } from './ui.js';
import { BiometricsClient } from '../clients/biometrics.js';
import { PLACEMENTS, FEATURE_SETS, pct } from './biometrics-names.js';
import { subjectsPanel, validationText } from './biometrics-subjects.js';

const TOP_FEATURES = 15;
const SUPERSCRIPT = { '-': '⁻', 0: '⁰', 1: '¹', 2: '²', 3: '³', 4: '⁴', 5: '⁵', 6: '⁶', 7: '⁷', 8: '⁸', 9: '⁹' };
const pValue = (p) => {
  if (p === null || p === undefined) return '—';
  if (p >= 1e-4) return p.toFixed(4);
  const [m, e] = p.toExponential(1).split('e');
  return `${m} × 10${[...String(Number(e))].map((c) => SUPERSCRIPT[c]).join('')}`;
};

/**
 * Builds the evaluation panel. `st` is the view's: its `result`, `status`,
 * `startJob`, `endJob`, `onProgress`, `showError` and `dropModel`.
 */
export function mountEvaluation(st, bridge) {
  const biometrics = new BiometricsClient(bridge);
  const { showError } = st;
  let tasks = [];
  let featureNames = [];
  const evPlacement = h('select', { id: 'bm-ev-placement', 'aria-label': 'evaluation sensor placement' }, ...Object.entries(PLACEMENTS).map(([k, v]) => h('option', { value: k }, v)));
  const evTask = h('select', { id: 'bm-ev-task', 'aria-label': 'task' }, h('option', { value: 'gender' }, 'gender'));
  const evValidation = h('select', { id: 'bm-ev-validation', 'aria-label': 'validation' },
    h('option', { value: 'subject' }, 'leave one subject out (new people)'), h('option', { value: '10fold' }, 'stratified 10-fold over steps (same people)'));
  const evGrouped = h('input', { type: 'checkbox', id: 'bm-ev-grouped', 'aria-label': 'bootstrap by subject' });
  const evFeatures = h('select', { id: 'bm-ev-features', 'aria-label': 'evaluation feature set' }, ...Object.entries(FEATURE_SETS).map(([k, v]) => h('option', { value: k }, v)));
  const evTrees = h('input', { type: 'number', id: 'bm-ev-trees', min: 1, max: 5000, step: 1, value: 400, 'aria-label': 'evaluation trees' });
  const evRun = h('button', { type: 'button', class: 'primary', id: 'bm-ev-run' }, 'Evaluate');
  const evError = h('p', { class: 'error', id: 'bm-ev-error', role: 'alert', hidden: true });
  const evFacts = h('div', { class: 'facts', id: 'bm-ev-facts' }, 'Cross-validates one task on the database’s recordings of one placement: the dissertation’s §4.3.');
  const evMetrics = h('div', { class: 'an-cards', id: 'bm-ev-metrics' });
  const evConfusion = h('div', { class: 'bm-confusion', id: 'bm-confusion' });
  const evRmse = h('div', { class: 'bm-rmse', id: 'bm-rmse' });
  const evImportance = h('div', { class: 'bm-importance', id: 'bm-importance' });
  const evSubjects = h('div', { id: 'bm-ev-subjects' });
  const evResults = h('div', { class: 'bm-ev-results', id: 'bm-ev-results', hidden: true },
    evSubjects, evMetrics, h('div', { class: 'bm-ev-grid' }, h('div', {}, evConfusion, evRmse), evImportance));
  const evPanel = h('section', { class: 'bm-eval', id: 'bm-eval', 'aria-label': 'evaluation' },
    h('h3', {}, 'Evaluation on the database’s subjects'),
    h('div', { class: 'bm-ev-controls' },
      h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Sensor'), evPlacement),
      h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Task'), evTask),
      h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Validation'), evValidation),
      h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Features'), evFeatures),
      h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Trees'), evTrees),
      h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Bootstrap by subject'), evGrouped),
      evRun),
    evFacts, evError, evResults);

  function showEvaluation(e) {
    const k = e.classNames.length;
    const facts = [
      `${e.task} · ${validationText(e.validation)} · ${FEATURE_SETS[e.featureSet] ?? e.featureSet} · ${e.trees} trees`,
      `${PLACEMENTS[e.placement] ?? e.placement} at ${e.rateHz} Hz`,
      `${e.testRows.toLocaleString('en')} steps tested of ${e.steps.toLocaleString('en')} (${e.subjects} subjects in the task${e.excludedRows ? `; ${e.excludedRows} steps without the label left out` : ''})`,
    ];
    evFacts.replaceChildren(...facts.flatMap((p, i) => (i ? [' · ', p] : [p])));
    for (const s of e.skippedFolds) evFacts.append(h('div', { class: 'warn' }, `skipped: ${s}`));
    evSubjects.replaceChildren(subjectsPanel(e));
    if (!e.regression) {
      evMetrics.replaceChildren(
        card('class-rate', 'class rate', pct(e.classRatePct, 1), { note: 'steps right' }),
        card('sensitivity', 'sensitivity', pct(e.sensitivityPct, 1), { note: k === 2 ? `${e.classNames[0]} as positive` : 'one vs rest, mean' }),
        card('specificity', 'specificity', pct(e.specificityPct, 1)),
        card('ppv', 'PPV', pct(e.ppvPct, 1), { note: 'precision' }),
        card('chi2', 'χ² p', pValue(e.chi2P), { note: 'independence of truth and prediction' }),
        card('subject-rate', 'subject rate', pct(e.subjectRatePct, 0), { note: 'subjects right (mean probability)' }),
      );
      const rowsTotal = e.confusion.map((r) => r.reduce((a, b) => a + b, 0));
      const colsTotal = e.classNames.map((_, j) => e.confusion.reduce((a, r) => a + r[j], 0));
      const total = rowsTotal.reduce((a, b) => a + b, 0);
      const head = h('tr', {}, h('th', { class: 'bm-corner' }, 'true ↓ · predicted →'), ...e.classNames.map((c) => h('th', {}, c)), h('th', {}, 'steps'));
      const body = e.confusion.map((row, i) => h('tr', {}, h('th', {}, e.classNames[i]),
        ...row.map((n, j) => {
          const share = rowsTotal[i] ? n / rowsTotal[i] : 0;
          const td = h('td', { class: i === j ? 'bm-diag' : '', dataset: { count: String(n) } }, h('span', { class: 'bm-count' }, String(n)), h('span', { class: 'bm-share' }, rowsTotal[i] ? `${(100 * share).toFixed(0)} %` : '—'));
          td.style.setProperty('--share', share.toFixed(3));
          return td;
        }),
        h('td', { class: 'bm-total' }, String(rowsTotal[i]))));
      const foot = h('tr', {}, h('th', {}, 'predicted'), ...colsTotal.map((n) => h('td', { class: 'bm-total' }, String(n))), h('td', { class: 'bm-total', id: 'bm-confusion-total' }, String(total)));
      evConfusion.replaceChildren(h('div', { class: 'hint' }, 'Confusion matrix: steps (share of the true class’s row)'), h('table', { class: 'bm-matrix', id: 'bm-confusion-table' }, h('thead', {}, head), h('tbody', {}, ...body, foot)));
      evRmse.replaceChildren();
    } else {
      const all = e.rmse.find((g) => g.group === 'all');
      evMetrics.replaceChildren(card('rmse', 'RMSE', all ? `${all.rmse.toFixed(1)} ${e.unit}` : '—', { note: `over ${all?.steps ?? 0} test steps` }));
      evConfusion.replaceChildren();
      evRmse.replaceChildren(h('div', { class: 'hint' }, `RMS error per group of subjects (${e.unit})`),
        h('table', { class: 'bm-matrix', id: 'bm-rmse-table' }, h('thead', {}, h('tr', {}, h('th', {}, 'group'), h('th', {}, 'steps'), h('th', {}, `RMSE (${e.unit})`))),
          h('tbody', {}, ...e.rmse.map((g) => h('tr', {}, h('th', {}, g.group), h('td', {}, String(g.steps)), h('td', {}, g.rmse.toFixed(2)))))));
    }
    const order = [...e.importancePct.keys()].sort((a, b) => e.importancePct[b] - e.importancePct[a]).slice(0, TOP_FEATURES);
    const top = e.importancePct[order[0]] || 1;
    evImportance.replaceChildren(h('div', { class: 'hint' }, `Feature importance (mean decrease in impurity, %): the ${order.length} largest of ${e.featureNames.length}`),
      ...order.map((i) => {
        const bar = h('span', { class: 'bm-bar' });
        bar.style.width = `${((100 * e.importancePct[i]) / top).toFixed(1)}%`;
        return h('div', { class: 'bm-imp-row', dataset: { feature: e.featureNames[i] } },
          h('span', { class: 'bm-imp-name', title: e.featureNames[i] }, e.featureNames[i]), h('span', { class: 'bm-imp-track' }, bar), h('span', { class: 'bm-imp-value' }, e.importancePct[i].toFixed(1)));
      }));
    evResults.hidden = false;
  }

  async function evaluate() {
    const trees = Math.round(Number(evTrees.value));
    const mine = st.startJob('evaluate', 'reading the recordings');
    showError(evError, '');
    evPanel.dataset.state = 'busy';
    try {
      const sameRate = st.result && st.result.placement === evPlacement.value ? st.result.rateHz : undefined;
      const e = await biometrics.evaluate({
        placement: evPlacement.value, rateHz: sameRate, task: evTask.value, validation: /** @type {'10fold' | 'subject'} */ (evValidation.value), featureSet: /** @type {import('../clients/biometrics.js').FeatureSet} */ (evFeatures.value), trees, seed: 0, groupBootstrap: evGrouped.checked,
      }, { signal: mine.controller.signal, terminateOnAbort: true, onProgress: st.onProgress });
      st.endJob(mine);
      showEvaluation(e);
      evPanel.dataset.state = 'ready';
      st.status.textContent = `evaluated in ${((performance.now() - mine.t0) / 1000).toFixed(1)} s`;
    } catch (err) {
      st.endJob(mine);
      if (err.name === 'AbortError') {
        evPanel.dataset.state = 'cancelled';
        // The worker restarted: a model it held is gone.
        st.dropModel();
        return;
      }
      evResults.hidden = true;
      showError(evError, err.message);
      evPanel.dataset.state = 'error';
    }
  }
  evRun.addEventListener('click', () => evaluate());

  biometrics.catalogue().then((c) => {
    tasks = c.tasks;
    featureNames = c.featureNames;
    evTask.replaceChildren(...tasks.map((t) => h('option', { value: t.name, title: t.regression ? `regression, ${t.unit}` : t.classes.join(' · ') }, t.regression ? `${t.name} (regression, ${t.unit})` : `${t.name} (${t.classes.join(' · ')})`)));
  }, (err) => showError(evError, `the tasks could not be listed: ${err.message}`));

  return {
    el: evPanel,
    run: evRun,
    /** Evaluates on `p`'s recordings (a placement) unless the user picks another. */
    setPlacement(p) {
      evPlacement.value = p;
    },
    evaluate,
    get featureNames() {
      return featureNames;
    },
  };
}
