// Biometrics view, the evaluation's subject-wise part (issue 22): the step and subject
// levels with their 95 % intervals beside the training-majority (or training-mean)
// baseline, each test subject's estimate with its interval, and a plain warning when the
// folds trained on fewer subjects than a model needs.
import { h } from './ui.js';
import { pct } from './biometrics-names.js';

/** @typedef {import('../clients/biometrics.js').Evaluation} Evaluation */

const range = (/** @type {[number, number] | null} */ ci, digits = 1) => (ci ? `${ci[0].toFixed(digits)}–${ci[1].toFixed(digits)}` : '—');
const num = (/** @type {number | null} */ v, digits = 1) => (v === null || v === undefined || !Number.isFinite(v) ? '—' : v.toFixed(digits));

/** What the validation measures, in words. */
export function validationText(/** @type {string} */ v) {
  if (v === 'subject' || v === 'loso') return 'leave one subject out (new people)';
  return 'stratified 10-fold over steps (the same people in training and test)';
}

/**
 * The levels table, the per-subject table and the warning of an evaluation.
 * @param {Evaluation} e
 * @returns {HTMLElement}
 */
export function subjectsPanel(e) {
  const unit = e.unit ?? '';
  const few = e.trainingSubjects < e.minTrainingSubjects;
  const warn = few
    ? h('div', { class: 'warn', id: 'bm-ev-few-subjects' },
      `Each fold trained on ${e.trainingSubjects} subject${e.trainingSubjects === 1 ? '' : 's'}: fewer than the ${e.minTrainingSubjects} a model needs to carry over to people it has not seen. Read the subject-level figure and its interval, not the step rate.`)
    : null;
  const head = e.regression
    ? h('tr', {}, h('th', {}, 'level'), h('th', {}, 'n'), h('th', {}, `RMSE (${unit})`), h('th', {}, '95 % interval'), h('th', {}, `MAE (${unit})`), h('th', {}, 'training-mean baseline'))
    : h('tr', {}, h('th', {}, 'level'), h('th', {}, 'n'), h('th', {}, 'class rate'), h('th', {}, '95 % interval (Wilson)'), h('th', {}, 'training-majority baseline'));
  const rows = e.levels.map((l) => h('tr', { dataset: { level: l.level } },
    h('th', {}, l.level === 'step' ? 'per step' : 'per subject'),
    h('td', {}, l.level === 'step' ? `${l.n.toLocaleString('en')} steps` : `${l.n} subjects`),
    ...(e.regression
      ? [h('td', {}, num(l.rmse, 2)), h('td', {}, range(l.rmseCi95, 2)), h('td', {}, num(l.mae, 2)), h('td', {}, num(l.baselineRmse, 2))]
      : [h('td', {}, pct(l.classRatePct, 1)), h('td', {}, `${range(l.ci95Pct)} %`), h('td', {}, pct(l.baselineClassRatePct, 1))])));
  const levels = h('table', { class: 'bm-matrix', id: 'bm-levels-table' }, h('thead', {}, head), h('tbody', {}, ...rows));
  const subjectHead = e.regression
    ? h('tr', {}, h('th', {}, 'subject'), h('th', {}, 'steps'), h('th', {}, `true (${unit})`), h('th', {}, `estimate (${unit})`), h('th', {}, 'steps’ 95 % range'), h('th', {}, 'baseline'))
    : h('tr', {}, h('th', {}, 'subject'), h('th', {}, 'steps'), h('th', {}, 'true'), h('th', {}, 'estimate'), h('th', {}, 'mean P'), h('th', {}, 'steps agreeing, 95 %'), h('th', {}, 'baseline'));
  const subjectRows = e.perSubject.map((s) => h('tr', { class: !e.regression && !s.right ? 'bm-wrong' : '', dataset: { subject: s.name } },
    h('th', {}, s.name), h('td', {}, String(s.steps)),
    ...(e.regression
      ? [h('td', {}, num(/** @type {number} */ (s.truth))), h('td', {}, num(/** @type {number} */ (s.estimate))), h('td', {}, `${num(s.low)}–${num(s.high)}`), h('td', {}, num(/** @type {number} */ (s.baseline)))]
      : [h('td', {}, String(s.truth)), h('td', {}, `${s.estimate}${s.right ? ' ✓' : ' ✗'}`), h('td', {}, num(s.probability, 2)), h('td', {}, `${num(s.low, 0)}–${num(s.high, 0)} %`), h('td', {}, String(s.baseline))])));
  return h('div', { class: 'bm-subjects', id: 'bm-subjects' },
    warn,
    h('div', { class: 'hint' }, `${validationText(e.validation)}${e.groupBootstrap ? ' · bootstrap by subject' : ''}`),
    levels,
    h('div', { class: 'hint' }, 'Each test subject from all their steps (mean probability; mean value)'),
    h('table', { class: 'bm-matrix', id: 'bm-subjects-table' }, h('thead', {}, subjectHead), h('tbody', {}, ...subjectRows)));
}
