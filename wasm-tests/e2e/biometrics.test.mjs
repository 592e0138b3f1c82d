// End-to-end tests of the Biometrics view (gender, height and age from single walking
// steps) on the built site with the real-data image: a Voisard lower-back recording of
// the database, its steps drawn over the vertical acceleration (pixels of the line and of
// the step bands), a model trained in the worker on the database's subjects, the estimate
// with confidence and agreement, the notice that the subject is in the training data and
// the retraining without it, the per-step strip and table, an evaluation whose confusion
// matrix sums to the tested steps with importance bars, a regression's RMSE groups, a
// model saved and loaded again, and errors shown in the view (a task with one class, a
// file that is no recording, a constant signal). Writes docs/screenshot-biometrics.png.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { openSite, appReady, ROOT } from './harness.mjs';

const DATA = resolve(process.env.FEWIMU_DATA ?? join(ROOT, '../shared/data'));
const GAIT = join(DATA, 'voisard2023_ipol_gait_imu/GaitData');
const REAL = join(ROOT, 'web/dist/db/real.sqlite');
const TRIAL = '4-1'; // subject 4: female, 176 cm, 35 years
const IMU = join(GAIT, `${TRIAL}_lb.txt`);
const HAVE = existsSync(IMU) && existsSync(REAL);
if (!HAVE && process.env.CI) throw new Error(`CI: the shared data or the real-data image is missing (${GAIT}, ${REAL})`);
const skip = !HAVE && `no shared data at ${DATA} or no ${REAL} (set FEWIMU_DATA and build)`;
const scratch = mkdtempSync(join(tmpdir(), 'fewimu-biometrics-'));

let site;

/** Waits until `fn()` (in the page) is true. */
const until = (page, fn, arg, timeout = 180_000) => page.waitForFunction(fn, arg, { timeout });

/** Starts a recording's analysis with `act`; returns the section's state when it settles. */
async function analyseWith(page, act) {
  await page.evaluate(() => (document.querySelector('#biometrics').dataset.state = 'waiting'));
  await act();
  await until(page, () => ['ready', 'error'].includes(document.querySelector('#biometrics').dataset.state));
  return page.evaluate(() => document.querySelector('#biometrics').dataset.state);
}

/** Clicks `selector`, which trains a model, and waits for the recording's estimate with it. */
async function trainWith(page, selector) {
  const before = await page.evaluate(() => window.fewimu.sections.biometrics.model?.modelId ?? 0);
  await page.click(selector);
  await until(page, (id) => {
    const s = window.fewimu.sections.biometrics;
    return (s.model && s.model.modelId > id && s.result?.prediction?.modelId === s.model.modelId && document.querySelector('#biometrics').dataset.state === 'ready')
      || !document.querySelector('#bm-error').hidden;
  }, before);
  assert.equal(await page.isHidden('#bm-error'), true, await page.textContent('#bm-error'));
}

async function evaluateWith(page, { task, validation, features = 'all', trees }) {
  await page.selectOption('#bm-ev-task', task);
  await page.selectOption('#bm-ev-validation', validation);
  await page.selectOption('#bm-ev-features', features);
  await page.fill('#bm-ev-trees', String(trees));
  await page.evaluate(() => (document.querySelector('#bm-eval').dataset.state = 'waiting'));
  await page.click('#bm-ev-run');
  await until(page, () => ['ready', 'error'].includes(document.querySelector('#bm-eval').dataset.state));
  return page.evaluate(() => document.querySelector('#bm-eval').dataset.state);
}

/** Pixels near each of `colors` inside a chart's plotting area. */
function plotPixels(page, index, colors) {
  return page.evaluate(({ index, colors }) => {
    const chart = window.fewimu.sections.biometrics.charts[index];
    const { left, top, width, height } = chart.bbox;
    const px = chart.ctx.getImageData(left, top, width, height).data;
    const counts = colors.map(() => 0);
    for (let i = 0; i < px.length; i += 4) {
      colors.forEach(([r, g, b], k) => {
        if (Math.abs(px[i] - r) + Math.abs(px[i + 1] - g) + Math.abs(px[i + 2] - b) < 40) counts[k]++;
      });
    }
    return { counts, area: width * height };
  }, { index, colors });
}

before(async () => {
  if (!HAVE) return;
  site = await openSite({ viewport: { width: 1280, height: 1560 } });
  await site.page.goto(`${site.url}#library`);
  assert.equal(await appReady(site.page), 'true');
  const { page } = site;
  if ((await page.inputValue('#db-select')) !== 'real.sqlite') {
    await page.selectOption('#db-select', 'real.sqlite');
    await until(page, () => /real\.sqlite/.test(document.querySelector('#db-info')?.textContent ?? ''), null, 120_000);
  }
  await page.click('a[data-section="biometrics"]');
  await until(page, () => document.querySelectorAll('#bm-db-source option').length > 10, null, 60_000);
});

after(async () => {
  await site?.close();
});

test('a Voisard recording of the database: steps drawn, a model trained here, the estimate with its confidence', { skip }, async () => {
  const { page } = site;
  const options = await page.$$eval('#bm-db-source option', (o) => o.map((x) => ({ value: x.value, text: x.textContent, group: x.parentElement.label })));
  const lb = options.find((o) => new RegExp(`^GaitData/${TRIAL}_lb\\.txt · voisard-4 \\(F, 176 cm, 35 y\\) · \\d+ @ 100 Hz$`).test(o.text));
  assert.ok(lb, `the trial is listed with its subject: ${options.filter((o) => /GaitData/.test(o.text)).slice(0, 8).map((o) => o.text).join(' | ')}`);
  assert.equal(lb.group, 'lower back');
  assert.match(await page.textContent('#bm-db-info'), /IMU recordings? in the open database; \d+ of them of 10 subjects with gender, height or age/);

  // Without a model: the steps alone.
  assert.equal(await analyseWith(page, () => page.selectOption('#bm-db-source', lb.value)), 'ready', await page.textContent('#bm-error'));
  assert.match(await page.textContent('#bm-facts'), /GaitData\/4-1_lb\.txt \(xsens_file \d+\) · Xsens \(database\) · 100 Hz · [\d.]+ s · .* · lower back · voisard-4: female, 176 cm, 35 years/);
  assert.match(await page.textContent('#bm-estimate'), /\d+ steps found\. Train a model/);
  const r0 = await page.evaluate(() => {
    const r = window.fewimu.sections.biometrics.result;
    return { steps: r.stepCount, pairs: r.steps.length, period: r.stepPeriodS };
  });
  assert.ok(r0.steps >= 20 && r0.pairs === 2 * r0.steps, `${r0.steps} steps`);
  assert.ok(r0.period > 0.4 && r0.period < 0.7, `period ${r0.period} s`);
  assert.match(await page.textContent('#bm-step-facts'), new RegExp(`${r0.steps} steps · period`));

  // Train (400 trees, all features) on the database's lower-back recordings.
  await trainWith(page, '#bm-train');
  const model = await page.evaluate(() => window.fewimu.sections.biometrics.model);
  assert.equal(model.trainedSubjects, 10);
  assert.equal(model.sensor, 'lb');
  assert.equal(model.trees, 400);
  assert.match(await page.textContent('#bm-model-info'), /Trained here.*lower back · all 56 features · 100 Hz · 400 trees.*steps of 10 subjects/s);

  // The estimate: gender with confidence and agreement, height and age.
  const gender = await page.$eval('#bm-estimate [data-key="gender"]', (el) => ({ value: el.dataset.value, text: el.textContent }));
  assert.ok(['female', 'male'].includes(gender.value), gender.text);
  assert.match(gender.text, /confidence \d+ % · agreement \d+ %.*recorded female/);
  assert.match(await page.textContent('#bm-estimate [data-key="height_cm"]'), /^height\d+ cm± [\d.]+ cm over the stepsrecorded 176 cm$/);
  assert.match(await page.textContent('#bm-estimate [data-key="age"]'), /(<40 y|40–49 y|≥50 y)confidence/);
  const agg = await page.evaluate(() => window.fewimu.sections.biometrics.result.prediction.aggregate);
  for (const k of ['gender', 'height', 'age']) assert.ok(agg[k].confidence > 0 && agg[k].confidence <= 1 && agg[k].agreement > 0 && agg[k].agreement <= 1, k);

  // The subject is in the training data, and the view says so.
  assert.equal(await page.getAttribute('#bm-notice', 'data-kind'), 'in-training');
  assert.match(await page.textContent('#bm-notice'), /voisard-4 is in the training data: the model is predicting steps it was trained on/);

  // Steps drawn: the vertical's line and the step bands inside the plotting area; the
  // P(female) strip; one table row per step.
  const signal = await plotPixels(page, 0, [[0x5b, 0x8d, 0xef]]);
  assert.ok(signal.counts[0] > 1500, `signal line pixels: ${signal.counts}`);
  const bands = await page.evaluate(() => {
    const c = window.fewimu.sections.biometrics.charts[0];
    const { left, top, width, height } = c.bbox;
    const px = c.ctx.getImageData(left, top + 2, width, 1).data; // the top row: bands, no line
    const colours = new Set();
    for (let i = 0; i < px.length; i += 4) colours.add(`${px[i]},${px[i + 1]},${px[i + 2]}`);
    return colours.size;
  });
  assert.ok(bands >= 2, `alternating step bands along the top of the plot: ${bands} colours`);
  const strip = await plotPixels(page, 1, [[232, 111, 166], [79, 143, 232]]);
  assert.ok(strip.counts[0] + strip.counts[1] > 0 || (await page.evaluate(() => window.fewimu.sections.biometrics.charts.length)) === 2, 'the strip is drawn');
  const rows = await page.$$eval('#bm-steps-table tbody tr', (r) => r.length);
  assert.equal(rows, r0.steps);
  assert.match(await page.textContent('#bm-steps-table thead'), /P\(female\).*height class.*age class.*height \(cm\).*age \(years\)/);
  assert.deepEqual(site.errors, []);
});

test('leave this subject out: retrained on the nine others, a fair test', { skip }, async () => {
  const { page } = site;
  await trainWith(page, '#bm-notice-leave-out');
  const model = await page.evaluate(() => window.fewimu.sections.biometrics.model);
  assert.equal(model.trainedSubjects, 9);
  assert.equal(model.leftOut.name, 'voisard-4');
  assert.equal(await page.isChecked('#bm-leave-out'), true);
  assert.equal(await page.getAttribute('#bm-notice', 'data-kind'), 'left-out');
  assert.match(await page.textContent('#bm-notice'), /voisard-4 was left out of training/);
  assert.match(await page.textContent('#bm-model-info'), /9 subjects.*without voisard-4/s);
  assert.match(await page.textContent('#bm-estimate [data-key="gender"]'), /confidence \d+ % · agreement \d+ %/);
});

test('an evaluation: the confusion matrix holds every tested step, metrics and importance bars', { skip }, async () => {
  const { page } = site;
  const names = await page.evaluate(() => window.fewimu.sections.biometrics.featureNames);
  assert.equal(names.length, 56);
  assert.equal(await evaluateWith(page, { task: 'gender', validation: 'subject', trees: 200 }), 'ready', await page.textContent('#bm-ev-error'));
  const facts = await page.textContent('#bm-ev-facts');
  const tested = Number(/([\d,]+) steps tested of ([\d,]+)/.exec(facts)[1].replace(/,/g, ''));
  assert.match(facts, /gender · leave one subject out \(new people\) · all 56 features · 200 trees · lower back at 100 Hz · [\d,]+ steps tested of [\d,]+ \(10 subjects in the task\)/);
  // Issue 22: the step and subject levels with their intervals, each subject once, and
  // the plain warning (each fold trained on 9 subjects, fewer than 20).
  assert.deepEqual(await page.$$eval('#bm-levels-table tbody tr', (r) => r.map((x) => x.dataset.level)), ['step', 'subject']);
  assert.match(await page.textContent('#bm-levels-table tbody tr[data-level="subject"]'), /per subject10 subjects[\d.]+ %[\d.]+–[\d.]+ %[\d.]+ %/);
  assert.equal((await page.$$('#bm-subjects-table tbody tr')).length, 10);
  assert.match(await page.textContent('#bm-ev-few-subjects'), /Each fold trained on 9 subjects: fewer than the 20 a model needs/);
  const counts = await page.$$eval('#bm-confusion-table tbody td[data-count]', (td) => td.map((x) => Number(x.dataset.count)));
  assert.equal(counts.length, 4);
  assert.equal(counts.reduce((a, b) => a + b, 0), tested, 'the matrix holds every tested step');
  assert.equal(Number(await page.textContent('#bm-confusion-total')), tested);
  const header = await page.$$eval('#bm-confusion-table thead th', (th) => th.map((x) => x.textContent));
  assert.deepEqual(header.slice(1), ['female', 'male', 'steps']);
  for (const key of ['class-rate', 'sensitivity', 'specificity', 'ppv', 'chi2', 'subject-rate']) {
    assert.ok(await page.$(`#bm-ev-metrics [data-key="${key}"]`), key);
  }
  const classRate = await page.textContent('#bm-ev-metrics [data-key="class-rate"] .an-card-value');
  const diag = counts[0] + counts[3];
  assert.equal(classRate, `${((100 * diag) / tested).toFixed(1)} %`);
  const bars = await page.$$eval('#bm-importance .bm-imp-row', (r) => r.map((x) => ({ name: x.dataset.feature, value: Number(x.querySelector('.bm-imp-value').textContent), width: x.querySelector('.bm-bar').style.width })));
  assert.equal(bars.length, 15);
  assert.ok(bars.every((b) => names.includes(b.name)), 'names from featureNames()');
  assert.equal(parseFloat(bars[0].width), 100);
  for (let i = 1; i < bars.length; i++) assert.ok(bars[i].value <= bars[i - 1].value, 'largest first');

  // For the picture: the cursor over a step of the fair-test estimate.
  const box = await page.$eval('#bm-signal .u-over', (e) => { const r = e.getBoundingClientRect(); return { x: r.left, y: r.top + r.height / 2, w: r.width }; });
  await page.mouse.move(box.x + 0.42 * box.w, box.y);
  await page.waitForTimeout(100);
  assert.match(await page.textContent('#bm-readout'), /^\d+\.\d\d s · (step \d+ · P\(female\) [\d.]+ · \d+ cm|between steps)$/);
  await page.screenshot({ path: join(ROOT, 'docs/screenshot-biometrics.png') });
  await site.screenshot('biometrics');

  // A regression: RMSE per group of subjects, no confusion matrix.
  assert.equal(await evaluateWith(page, { task: 'height_cm', validation: '10fold', features: 'acc', trees: 60 }), 'ready', await page.textContent('#bm-ev-error'));
  const groups = await page.$$eval('#bm-rmse-table tbody tr', (r) => r.map((x) => x.querySelector('th').textContent));
  assert.equal(groups[0], 'all');
  assert.ok(groups.includes('female') && groups.includes('male'), groups.join(', '));
  assert.match(await page.textContent('#bm-ev-metrics [data-key="rmse"]'), /RMSE[\d.]+ cmover \d+ test steps/);
  assert.equal(await page.$('#bm-confusion-table'), null);
  assert.equal(await page.$$eval('#bm-importance .bm-imp-row', (r) => r.length), 15);

  // A task with one class: the error in the panel, not only in the console.
  assert.equal(await evaluateWith(page, { task: 'height_female', validation: '10fold', trees: 10 }), 'error');
  assert.equal(await page.textContent('#bm-ev-error'), 'evaluateBiometrics: height_female: every step is of one class (171–179 cm), nothing to tell apart');
  assert.equal(await page.isHidden('#bm-ev-results'), true);
  assert.deepEqual(site.errors, []);
});

test('a model saved from the view loads again and gives the same estimate', { skip }, async () => {
  const { page } = site;
  const before = await page.evaluate(() => window.fewimu.sections.biometrics.result.prediction.aggregate);
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#bm-save-model')]);
  assert.equal(download.suggestedFilename(), 'fewimu-biometrics-lb-all.bin');
  const saved = join(scratch, download.suggestedFilename());
  await download.saveAs(saved);
  assert.equal(readFileSync(saved).subarray(0, 6).toString('latin1'), 'FWBIOM');
  await page.setInputFiles('#bm-model-file', saved);
  await until(page, () => window.fewimu.sections.biometrics.model?.origin === 'file' && window.fewimu.sections.biometrics.result?.prediction?.modelId === window.fewimu.sections.biometrics.model.modelId && document.querySelector('#biometrics').dataset.state === 'ready');
  assert.match(await page.textContent('#bm-model-info'), /Loaded: fewimu-biometrics-lb-all\.bin.*9 subjects/s);
  // The file carries the names of the subjects it was trained on: the left-out subject is
  // known not to be among them.
  assert.equal(await page.getAttribute('#bm-notice', 'data-kind'), 'unseen');
  assert.deepEqual(await page.evaluate(() => window.fewimu.sections.biometrics.result.prediction.aggregate), before);
  // Not a model: the error in the view.
  const bogus = join(scratch, 'model.bin');
  writeFileSync(bogus, 'not a model at all');
  await page.setInputFiles('#bm-model-file', bogus);
  await until(page, () => !document.querySelector('#bm-error').hidden);
  assert.equal(await page.textContent('#bm-error'), 'model.bin: BiometricsModel.fromBytes: model: not a fewimu biometrics model (no FWBIOM magic at byte 0)');
  assert.deepEqual(site.errors, []);
});

test('bad files show their error in the view: not a recording, a constant signal, too short', { skip }, async () => {
  const { page } = site;
  await page.check('#bm-mode-file');
  const bad = async (file) => {
    assert.equal(await analyseWith(page, () => page.setInputFiles('#bm-file', file)), 'error');
    assert.equal(await page.isVisible('#bm-error'), true);
    assert.equal(await page.isHidden('#bm-plots'), true, 'no stale plots beside an error');
    assert.equal(await page.$$eval('#bm-estimate .an-card', (c) => c.length), 0);
    return page.textContent('#bm-error');
  };
  const garbage = join(scratch, 'notes.txt');
  writeFileSync(garbage, 'hello\nthis is not a recording\n');
  assert.match(await bad(garbage), /^notes\.txt: readImu: /);
  const lines = readFileSync(IMU, 'utf8').split('\n');
  // The trial with every sample equal to its first: standing perfectly still.
  const first = lines[2];
  const constant = join(scratch, 'still_lb.txt');
  writeFileSync(constant, [lines[0], lines[1], ...lines.slice(2).filter(Boolean).map((l, i) => [String(i), ...first.split('\t').slice(1)].join('\t'))].join('\n'));
  assert.match(await bad(constant), /^still_lb\.txt: (BiometricsModel\.predict|segmentSteps): the vertical acceleration is constant \(range 0\.00e0 m\/s²\): no steps to find$/);
  const short = join(scratch, 'short_lb.txt');
  writeFileSync(short, lines.slice(0, 152).join('\n'));
  assert.match(await bad(short), /^short_lb\.txt: (BiometricsModel\.predict|segmentSteps): no steps found: 1\.50 s recorded; at least 2\.42 s are needed/);
  await site.screenshot('biometrics-error');
  // The trial as a file: its estimate again (the model predicts files too).
  assert.equal(await analyseWith(page, () => page.setInputFiles('#bm-file', IMU)), 'ready', await page.textContent('#bm-error'));
  assert.equal(await page.isHidden('#bm-error'), true);
  assert.match(await page.textContent('#bm-facts'), /4-1_lb\.txt · Xsens Awinda text · 100 Hz/);
  assert.match(await page.textContent('#bm-estimate [data-key="gender"]'), /confidence/);
  assert.deepEqual(site.errors, []);
});
