// End-to-end tests of the Analysis view (ground contacts from one lower-trunk IMU) on the
// built site: a real Voisard lower-back trial and its labels through the file inputs, the
// three uPlot plots drawn (pixels of their data colours inside the plotting areas), the
// summary equal to the native CLI's figures for the same trial (`fewimu contacts detect`
// and `eval`), the other method, a database recording that is the same trial, and bad
// files shown as plain errors. Writes docs/screenshot-contacts.png.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, symlinkSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { openSite, appReady, ROOT } from './harness.mjs';

const DATA = resolve(process.env.FEWIMU_DATA ?? join(ROOT, '../shared/data'));
const GAIT = join(DATA, 'voisard2023_ipol_gait_imu/GaitData');
const TRIAL = '1-1';
const IMU = join(GAIT, `${TRIAL}_lb.txt`);
const LABELS = join(GAIT, `${TRIAL}.json`);
const NO_GYRO = join(DATA, 'xsens_mt_opensense_example/MT_012005D6_009-001_00B42268.txt');
const REAL = join(ROOT, 'web/dist/db/real.sqlite');
const HAVE = existsSync(IMU);
if (!HAVE && process.env.CI) throw new Error(`CI: the shared data is missing (${GAIT})`);
const skip = !HAVE && `no shared data at ${DATA} (set FEWIMU_DATA)`;
const scratch = mkdtempSync(join(tmpdir(), 'fewimu-analysis-'));

let site;

function cli(...args) {
  return JSON.parse(execFileSync('cargo', ['run', '--release', '--quiet', '-p', 'fewimu-cli', '--', ...args], { cwd: ROOT, encoding: 'utf8', maxBuffer: 64 << 20 }));
}

/** Waits for the view to finish a run; returns 'ready' or 'error'. */
async function settled(page) {
  await page.waitForFunction(() => ['ready', 'error'].includes(document.querySelector('#analysis').dataset.state), null, { timeout: 120_000 });
  return page.evaluate(() => document.querySelector('#analysis').dataset.state);
}

/** Starts a run with `act` and waits for it to settle. */
async function runWith(page, act) {
  await page.evaluate(() => (document.querySelector('#analysis').dataset.state = 'waiting'));
  await act();
  return settled(page);
}

const card = (page, key) => page.$eval(`#an-summary [data-key="${key}"]`, (el) => ({ value: el.dataset.value, text: el.querySelector('.an-card-value').textContent }));

/**
 * Pixels of each plot's canvas inside its plotting area: how many are near `colors`
 * (per colour), counted in the page.
 */
function plotPixels(page, id, colors) {
  return page.evaluate(({ id, colors }) => {
    const chart = window.fewimu.sections.analysis.charts.find((c) => c.root.parentElement.parentElement.id === id);
    const { left, top, width, height } = chart.bbox;
    const px = chart.ctx.getImageData(left, top, width, height).data;
    const counts = colors.map(() => 0);
    for (let i = 0; i < px.length; i += 4) {
      if (px[i + 3] < 200) continue;
      colors.forEach(([r, g, b], k) => {
        if (Math.abs(px[i] - r) + Math.abs(px[i + 1] - g) + Math.abs(px[i + 2] - b) < 60) counts[k]++;
      });
    }
    return { counts, area: width * height };
  }, { id, colors });
}

before(async () => {
  if (!HAVE) return;
  site = await openSite({ viewport: { width: 1280, height: 1000 } });
  await site.page.goto(`${site.url}#analysis`);
  assert.equal(await appReady(site.page), 'true');
});

after(async () => {
  await site?.close();
});

test('a Voisard trial and its labels through the file inputs: plots drawn, summary = the CLI', { skip }, async () => {
  const { page } = site;
  assert.equal(await runWith(page, () => page.setInputFiles('#an-file', IMU)), 'ready', await page.textContent('#an-error'));
  assert.equal(await runWith(page, () => page.setInputFiles('#an-labels', LABELS)), 'ready', await page.textContent('#an-error'));
  const facts = await page.textContent('#an-facts');
  assert.match(facts, /1-1_lb\.txt · Xsens Awinda text · 100 Hz · 30\.37 s · 3,037 samples/);
  assert.match(facts, /forward \[0, 0, −1\] \(auto\)/, 'an Xsens file gets the lower-back mounting');
  assert.match(facts, /ground truth: 1-1\.json/);

  // The CLI on the same trial (the Voisard layout: a folder with the recording and its labels).
  const native = cli('contacts', 'detect', IMU, '--forward', '0,0,-1', '--json');
  const dir = join(scratch, 'voisard');
  execFileSync('mkdir', ['-p', dir]);
  for (const f of [IMU, LABELS]) if (!existsSync(join(dir, f.split('/').pop()))) symlinkSync(f, join(dir, f.split('/').pop()));
  const evaluated = cli('contacts', 'eval', '--dataset', 'voisard', dir, '--json').trials[0];
  assert.equal(evaluated.trial, TRIAL);

  const steps = await card(page, 'steps');
  assert.equal(Number(steps.value), native.steps.length);
  assert.equal(steps.text, String(native.steps.length));
  const reliable = await card(page, 'reliable');
  assert.equal(Number(reliable.value), native.reliable_frames_pct);
  assert.equal(reliable.text, `${native.reliable_frames_pct.toFixed(1)} %`);
  const f1 = await card(page, 'f1-100');
  assert.equal(Number(f1.value), evaluated.ic_f1_100ms);
  assert.equal(f1.text, evaluated.ic_f1_100ms.toFixed(3));
  const f1Wide = await card(page, 'f1-500');
  assert.equal(Number(f1Wide.value), evaluated.ic_f1_500ms);
  const lr = await card(page, 'lr');
  assert.equal(Number(lr.value), evaluated.lr_classified_pct);
  assert.equal(lr.text, `${evaluated.lr_classified_pct.toFixed(1)} %`);
  const frames = await card(page, 'frames');
  assert.equal(frames.value, `${evaluated.left_frames_pct}/${evaluated.right_frames_pct}`);
  // Cadence: 60 × reliable steps / their summed duration, from the CLI's steps.
  const reliableSteps = native.steps.filter((s) => s.end_s > s.ic_s);
  const cadence = (60 * reliableSteps.length) / reliableSteps.reduce((a, s) => a + (s.end_s - s.ic_s), 0);
  const shown = await card(page, 'cadence');
  assert.ok(Math.abs(Number(shown.value) - cadence) < 1e-6, `cadence ${shown.value} vs ${cadence}`);

  // The per-frame states the page draws are the CLI's, run by run.
  const result = await page.evaluate(() => {
    const r = window.fewimu.sections.analysis.result;
    const expand = (rle) => {
      const s = new Array(r.frames).fill('U');
      for (let k = 0; k < rle.length; k += 3) for (let f = rle[k]; f < rle[k + 1]; f++) s[f] = 'UCS'[rle[k + 2]];
      return s.join('');
    };
    return { left: expand(r.detected.left), right: expand(r.detected.right), truthLeft: expand(r.truth.left) };
  });
  assert.equal(result.left, native.left);
  assert.equal(result.right, native.right);
  const labels = JSON.parse(readFileSync(LABELS, 'utf8').replaceAll('NaN', 'null'));
  const [s0, e0] = labels.LeftFootEvents[0];
  assert.equal(result.truthLeft.slice(s0, e0), 'S'.repeat(e0 - s0), 'the first labelled left swing');
  assert.equal(result.truthLeft[labels.TrialBoundaries[0] - 1], 'U', 'unlabelled before the trial');

  // Pixels: the signal's blue line, the spectrogram's bright viridis points, the patches'
  // black and white.
  const signal = await plotPixels(page, 'an-signal', [[0x5b, 0x8d, 0xef], [0xff, 0x6b, 0x5e], [0x3f, 0xcf, 0x74]]);
  assert.ok(signal.counts[0] > 2000, `signal line pixels: ${signal.counts}`);
  assert.ok(signal.counts[1] > 100 && signal.counts[2] > 100, `left and right contact marks: ${signal.counts}`);
  const spectro = await plotPixels(page, 'an-spectrogram', [[0xfd, 0xe7, 0x25], [0x26, 0x82, 0x8e], [0x44, 0x01, 0x54]]);
  assert.ok(spectro.counts.every((n) => n > 200), `strong, middle and weak points: ${spectro.counts}`);
  const states = await plotPixels(page, 'an-states', [[0, 0, 0], [0xf4, 0xf6, 0xf8], [0x7d, 0x89, 0x96]]);
  assert.ok(states.counts[0] > 0.15 * states.area && states.counts[1] > 0.05 * states.area, `contact and swing patches: ${states.counts} of ${states.area}`);
  assert.ok(states.counts[2] > 100, `unreliable patches: ${states.counts}`);

  // The three plotting areas line up on one time axis, and a drag on one zooms all three.
  const scales = () => page.evaluate(() => window.fewimu.sections.analysis.charts.map((c) => [c.bbox.left, c.bbox.width, c.scales.x.min, c.scales.x.max]));
  const box = await page.$eval('#an-states .u-over', (e) => { const r = e.getBoundingClientRect(); return { x: r.left, y: r.top + r.height / 2, w: r.width }; });
  await page.mouse.move(box.x + 0.2 * box.w, box.y);
  await page.mouse.down();
  await page.mouse.move(box.x + 0.4 * box.w, box.y, { steps: 5 });
  await page.mouse.up();
  await page.waitForTimeout(50);
  const zoomed = await scales();
  for (const c of zoomed) assert.deepEqual(c, zoomed[0]);
  const [, , min, max] = zoomed[0];
  assert.ok(min > 0.15 * 30.36 && max < 0.45 * 30.36 && max - min > 4, `zoomed to ${min}–${max} s`);
  await page.dblclick('#an-signal .u-over');
  await page.waitForTimeout(50);
  for (const c of await scales()) assert.deepEqual(c.slice(2), [0, 30.36], 'a double-click shows everything again');

  // For the picture: the cursor on a left stance of the walk, the readout beside the legend.
  await page.mouse.move(box.x + (8.3 / 30.36) * box.w, box.y);
  await page.waitForTimeout(100);
  assert.match(await page.textContent('#an-readout'), /^8\.\d\d s · L (ground|air) · R (ground|air) · truth L (ground|air) · R (ground|air)$/);
  await page.screenshot({ path: join(ROOT, 'docs/screenshot-contacts.png') });
  await site.screenshot('analysis-contacts');
  assert.deepEqual(site.errors, []);
});

test('the dissertation method: its states and steps are the CLI’s, the spectrogram its own points', { skip }, async () => {
  const { page } = site;
  assert.equal(await runWith(page, () => page.selectOption('#an-method', 'dissertation')), 'ready', await page.textContent('#an-error'));
  const native = cli('contacts', 'detect', IMU, '--method', 'dissertation', '--forward', '0,0,-1', '--json');
  assert.equal(Number((await card(page, 'steps')).value), native.steps.length);
  assert.equal(Number((await card(page, 'reliable')).value), native.reliable_frames_pct);
  assert.match(await page.textContent('#an-facts'), /dissertation method/);
  const spectro = await plotPixels(page, 'an-spectrogram', [[0xfd, 0xe7, 0x25]]);
  assert.ok(spectro.counts[0] > 200, `strong points: ${spectro.counts}`);
  // The causal (live) detector: the CLI's --stream figures.
  assert.equal(await runWith(page, () => page.selectOption('#an-method', 'causal')), 'ready', await page.textContent('#an-error'));
  const causal = cli('contacts', 'detect', IMU, '--stream', '--forward', '0,0,-1', '--json');
  assert.ok(causal.latency_s > 0 && causal.latency_s <= 0.25, JSON.stringify(causal.latency_s));
  assert.ok(causal.steps.filter((x) => x.fc_s !== null).length > 0.8 * causal.steps.length, 'toe-offs in most steps');
  assert.equal(Number((await card(page, 'steps')).value), causal.steps.length);
  assert.equal(Number((await card(page, 'reliable')).value), causal.reliable_frames_pct);
  assert.match(await page.textContent('#an-facts'), /causal \(live\) detector, final after 0\.23 s/);
  await runWith(page, () => page.selectOption('#an-method', 'gait'));
  // A custom forward axis equal to the preset gives the same figures.
  const before = (await card(page, 'lr')).value;
  await page.selectOption('#an-axis', 'custom');
  await settled(page);
  await page.fill('#an-axis-z', '-1');
  assert.equal(await runWith(page, () => page.dispatchEvent('#an-axis-z', 'change')), 'ready');
  assert.match(await page.textContent('#an-facts'), /forward \[0, 0, −1\] ·/);
  assert.equal((await card(page, 'lr')).value, before);
  await runWith(page, () => page.selectOption('#an-axis', 'auto'));
});

test('uPlot is bundled and precached: nothing is fetched for the plots', { skip }, async () => {
  const sw = readFileSync(join(ROOT, 'web/dist/sw.js'), 'utf8');
  const assets = JSON.parse(sw.match(/const ASSETS = (\[[^\]]*\])/)[1]);
  const css = assets.filter((a) => a.endsWith('.css'));
  assert.ok(css.some((a) => readFileSync(join(ROOT, 'web/dist', a), 'utf8').includes('.uplot')), `uPlot's stylesheet is in a precached file: ${css}`);
  const js = assets.filter((a) => a.endsWith('.js') && !a.includes('worker'));
  assert.ok(js.some((a) => readFileSync(join(ROOT, 'web/dist', a), 'utf8').includes('u-over')), 'uPlot is in a precached script');
  for (const url of site.requests) assert.ok(url.startsWith(site.url), `request outside the app: ${url}`);
});

test('bad files show their error plainly: no gyroscope, not an IMU file, too short', { skip }, async () => {
  const { page } = site;
  const bad = async (file) => {
    assert.equal(await runWith(page, () => page.setInputFiles('#an-file', file)), 'error');
    assert.equal(await page.isVisible('#an-error'), true);
    assert.equal(await page.isHidden('#an-plots'), true, 'no stale plots beside an error');
    assert.equal(await page.$$eval('#an-summary .an-card', (c) => c.length), 0);
    return page.textContent('#an-error');
  };
  assert.match(await bad(NO_GYRO), /^MT_012005D6_009-001_00B42268\.txt: trunkOfImu: the recording has no gyroscope channels: left\/right needs the trunk's angular velocity$/);
  const garbage = join(scratch, 'notes.txt');
  writeFileSync(garbage, 'hello\nthis is not a recording\n');
  assert.match(await bad(garbage), /^notes\.txt: readImu: /);
  const short = join(scratch, 'short_lb.txt');
  writeFileSync(short, readFileSync(IMU, 'utf8').split('\n').slice(0, 202).join('\n'));
  assert.match(await bad(short), /^detectContacts: 2\.00 s recorded \(200 samples at 100 Hz\): the detectors need at least 3 s/);
  const noGyro = join(scratch, 'nan-gyro_lb.txt');
  writeFileSync(noGyro, readFileSync(IMU, 'utf8').split('\n').map((l, i) => (i >= 2 && l ? l.split('\t').map((v, k) => (k >= 4 && k <= 6 ? 'NaN' : v)).join('\t') : l)).join('\n'));
  assert.match(await bad(noGyro), /trunkOfImu: the gyroscope's x axis has no value at all \(every sample is NaN\)/);
  await site.screenshot('analysis-error');
  // Back to a good file: the error goes, the plots return.
  assert.equal(await runWith(page, () => page.setInputFiles('#an-file', IMU)), 'ready');
  assert.equal(await page.isHidden('#an-error'), true);
  assert.deepEqual(site.errors, []);
});

test('a recording of the database: the same trial as stored rows gives the same states', { skip: skip || (!existsSync(REAL) && `no ${REAL}: build with the shared data`) }, async () => {
  const { page } = site;
  const fromFile = await page.evaluate(() => {
    const r = window.fewimu.sections.analysis.result;
    return { left: Array.from(r.detected.left), right: Array.from(r.detected.right), steps: r.summary.steps };
  });
  await page.goto(`${site.url}#library`);
  if ((await page.inputValue('#db-select')) !== 'real.sqlite') {
    await page.selectOption('#db-select', 'real.sqlite');
    await page.waitForFunction(() => /real\.sqlite/.test(document.querySelector('#db-info')?.textContent ?? ''), null, { timeout: 120_000 });
  }
  await page.click('a[data-section="analysis"]');
  await page.check('#an-mode-db');
  await page.waitForFunction(() => document.querySelectorAll('#an-db-source option').length > 10, null, { timeout: 60_000 });
  const options = await page.$$eval('#an-db-source option', (o) => o.map((x) => ({ value: x.value, text: x.textContent, disabled: x.disabled })));
  const lb = options.find((o) => o.text.startsWith(`GaitData/${TRIAL}_lb.txt · lb, lowerback · 3037 @ 100 Hz`));
  assert.ok(lb, `the trial is listed: ${options.slice(0, 12).map((o) => o.text).join(' | ')}`);
  assert.ok(options.find((o) => /00B42268.*no gyroscope/.test(o.text))?.disabled, 'a recording without gyroscope cannot be chosen');
  assert.equal(await runWith(page, () => page.selectOption('#an-db-source', lb.value)), 'ready', await page.textContent('#an-error'));
  assert.match(await page.textContent('#an-facts'), /GaitData\/1-1_lb\.txt \(xsens_file \d+\) · Xsens \(database\) · 100 Hz · 30\.37 s/);
  const fromDb = await page.evaluate(() => {
    const r = window.fewimu.sections.analysis.result;
    return { left: Array.from(r.detected.left), right: Array.from(r.detected.right), steps: r.summary.steps };
  });
  assert.deepEqual(fromDb, fromFile);
  assert.deepEqual(site.errors, []);
});
