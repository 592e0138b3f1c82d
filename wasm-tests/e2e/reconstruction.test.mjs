// End-to-end tests of the Reconstruction view (full-body motion from wrist and trunk
// accelerometers, dissertation ch. 3) on the built site with the real-data image: a
// knowledge base built from HDM05's motions by an SQL query with the progress bar
// moving, stored in the database and listed; a test motion (left out of the base)
// reconstructed by OLNG and GCCMR with setup E, drawn on one clock (ground truth red,
// OLNG green, GCCMR blue), the error-over-time plot and the cards with finite RMS, stage
// times and frames per second; and errors shown in the view (an SQL error, a query that
// selects no skeletal motion). Writes docs/screenshot-reconstruction.png.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { openSite, appReady, ROOT } from './harness.mjs';

const REAL = join(ROOT, 'web/dist/db/real.sqlite');
const HAVE = existsSync(REAL);
if (!HAVE && process.env.CI) throw new Error(`CI: the real-data image is missing (${REAL})`);
const skip = !HAVE && `no ${REAL} (build with the shared data)`;

let site;
const until = (page, fn, arg, timeout = 300_000) => page.waitForFunction(fn, arg, { timeout });

/** Clicks `selector` and waits for the view's job to end; returns the error text or ''. */
async function jobWith(page, selector) {
  await page.click(selector);
  await until(page, () => !document.querySelector('#reconstruction').dataset.job);
  return (await page.isHidden('#rc-error')) ? '' : page.textContent('#rc-error');
}

before(async () => {
  if (!HAVE) return;
  site = await openSite({ viewport: { width: 1400, height: 1000 } });
  await site.page.goto(`${site.url}#library`);
  assert.equal(await appReady(site.page), 'true');
  const { page } = site;
  if ((await page.inputValue('#db-select')) !== 'real.sqlite') {
    await page.selectOption('#db-select', 'real.sqlite');
    await until(page, () => /real\.sqlite/.test(document.querySelector('#db-info')?.textContent ?? ''), null, 120_000);
  }
  await page.click('a[data-section="reconstruction"]');
  await until(page, () => document.querySelector('#reconstruction').dataset.loaded === 'true' && document.querySelectorAll('#rc-motion option').length > 10, null, 60_000);
});

/** Opens image `file` in the Library and comes back to the view. */
async function openImage(page, file) {
  await page.click('a[data-section="library"]');
  if ((await page.inputValue('#db-select')) !== file) {
    await page.selectOption('#db-select', file);
    await until(page, (f) => new RegExp(f.replace('.', '\\.')).test(document.querySelector('#db-info')?.textContent ?? ''), file, 120_000);
  }
  await page.evaluate(() => delete document.querySelector('#reconstruction').dataset.loaded);
  await page.click('a[data-section="reconstruction"]');
  await until(page, () => document.querySelector('#reconstruction').dataset.loaded === 'true', null, 60_000);
}

after(async () => {
  await site?.close();
});

test('errors are shown in the view: an SQL error, a query without skeletal motions', { skip }, async () => {
  const { page } = site;
  const query = await page.inputValue('#rc-query');
  assert.equal(query, "SELECT id FROM motion WHERE source = 'HDM05'");
  await page.fill('#rc-query', 'SELECT nonsense FROM motion');
  assert.match(await jobWith(page, '#rc-build'), /^skeletalTakesOfQuery: .*no such column: nonsense/);
  await page.fill('#rc-query', "SELECT id FROM motion WHERE source = 'Voisard2023'");
  assert.match(await jobWith(page, '#rc-build'), /the query selects 20 motions, none with a skeletal \(AMC or BVH\) take/);
  await page.fill('#rc-query', "SELECT name FROM motion");
  assert.match(await jobWith(page, '#rc-build'), /no motion_id or id column \(columns: name\)/);
  await page.fill('#rc-query', query);
  // A site map that is not one: refused before any clip is read, naming the site.
  await page.click('.rc-sites summary');
  await page.fill('#rc-sites', '{"left knee": "ltibia"}');
  assert.match(await jobWith(page, '#rc-build'), /^KnowledgeBaseBuilder: site map: 'left knee' is not a site \(1–5, left ankle/);
  await page.fill('#rc-sites', '{"left ankle": ');
  assert.match(await jobWith(page, '#rc-build'), /site map: not JSON/);
  await page.fill('#rc-sites', '');
});

test('a base from HDM05 with the progress bar, stored and listed; a test motion reconstructed by OLNG and GCCMR', { skip }, async () => {
  const { page } = site;
  // Watch the progress bar while the base is built.
  await page.evaluate(() => {
    const seen = (window.__rcProgress = { shown: false, values: new Set(), max: 0 });
    const bar = document.querySelector('#rc-progress-bar');
    const box = document.querySelector('#rc-progress');
    new MutationObserver(() => {
      if (!box.hidden) seen.shown = true;
      if (bar.hasAttribute('value')) {
        seen.values.add(bar.value);
        seen.max = Math.max(seen.max, bar.max);
      }
    }).observe(document.querySelector('#reconstruction'), { subtree: true, attributes: true, childList: true, characterData: true });
  });
  const t0 = Date.now();
  assert.equal(await jobWith(page, '#rc-build'), '');
  const buildS = (Date.now() - t0) / 1000;
  const seen = await page.evaluate(() => ({ shown: window.__rcProgress.shown, values: [...window.__rcProgress.values], max: window.__rcProgress.max }));
  assert.ok(seen.shown, 'the progress bar was shown');
  assert.ok(seen.values.length >= 5 && seen.max >= 20, `the bar moved: ${seen.values.length} values, max ${seen.max}`);
  const status = await page.textContent('#rc-status');
  const m = /base “HDM05”: (\d+) takes → (\d+) clips, ([\d,]+) frames in ([\d.]+) s/.exec(status);
  assert.ok(m, status);
  assert.ok(Number(m[1]) >= 40, status);
  assert.equal(await page.inputValue('#rc-base'), 'HDM05');
  assert.match(await page.textContent('#rc-base-info'), /\d+ clips · [\d,]+ frames at 25 Hz/);
  console.log(`# base: ${status} (${buildS.toFixed(1)} s in the test)`);

  // The base is in the database.
  const stored = await page.evaluate(() => window.fewimu.bridge.call('sql', { sql: 'SELECT name, frame_count, clip_count, length(bytes) AS n, (SELECT count(*) FROM knowledge_base_motion) AS takes FROM knowledge_base' }));
  const rows = stored.statements[0].rows;
  assert.equal(rows.length, 1);
  assert.equal(rows[0][0], 'HDM05');
  assert.equal(rows[0][4], Number(m[1]));

  // Reconstruct the default test motion with setup E and both methods.
  await page.selectOption('#rc-setup', 'E');
  await page.selectOption('#rc-method', 'both');
  const motion = await page.$eval('#rc-motion', (s) => s.selectedOptions[0].textContent);
  assert.match(motion, /^HDM_/);
  const t1 = Date.now();
  assert.equal(await jobWith(page, '#rc-run'), '');
  console.log(`# reconstructed ${motion} in ${((Date.now() - t1) / 1000).toFixed(1)} s`);
  await until(page, () => document.querySelector('#reconstruction').dataset.result === 'true');
  assert.match(await page.textContent('#rc-facts'), /HDM_.* frames at 25 Hz .* setup E \[3 4 5\] · base “HDM05” .*\(the test motion left out\)/);

  const cards = await page.$$eval('#rc-cards .an-card', (c) => Object.fromEntries(c.map((x) => [x.dataset.key, Number(x.dataset.value)])));
  for (const k of ['rms-olng', 'rms-gccmr']) assert.ok(Number.isFinite(cards[k]) && cards[k] > 0 && cards[k] < 60, `${k} = ${cards[k]}`);
  for (const k of ['kd-build', 'nn', 'graph', 'synth', 'fps']) assert.ok(Number.isFinite(cards[k]) && cards[k] >= 0, `${k} = ${cards[k]}`);
  assert.ok(cards.fps > 1, `fps ${cards.fps}`);
  console.log(`# RMS OLNG ${cards['rms-olng'].toFixed(1)} cm, GCCMR ${cards['rms-gccmr'].toFixed(1)} cm; kd ${cards['kd-build'].toFixed(0)} ms; per frame NN ${cards.nn.toFixed(2)}, graph ${cards.graph.toFixed(2)}, synth ${cards.synth.toFixed(2)} ms; ${cards.fps.toFixed(0)} fps`);

  // The result in the page: three motions on one clock with the dissertation's colours;
  // the per-frame errors plotted.
  const r = await page.evaluate(() => {
    const s = window.fewimu.sections.reconstruction.result;
    return { frames: s.frames, methods: Object.keys(s.methods), lens: Object.values(s.methods).map((m) => [m.fk.length, m.errorCm.length]), truth: s.truth.fk.length, joints: s.parents.length, finite: Object.values(s.methods).every((m) => m.fk.every(Number.isFinite) && m.errorCm.every(Number.isFinite)) };
  });
  assert.deepEqual(r.methods, ['olng', 'gccmr']);
  assert.equal(r.truth, r.frames * r.joints * 7);
  for (const [fk, err] of r.lens) {
    assert.equal(fk, r.frames * r.joints * 7);
    assert.equal(err, r.frames);
  }
  assert.ok(r.finite);
  assert.equal(await page.getAttribute('#rc-plot', 'data-series'), '2');
  const legend = await page.textContent('#rc-legend');
  assert.match(legend, /ground truth.*OLNG.*GCCMR/);
  // The plot's lines: green and blue pixels in the plotting area.
  const px = await page.evaluate(() => {
    const c = document.querySelector('#rc-plot canvas');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const near = ([r, g, b]) => {
      let n = 0;
      for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - r) + Math.abs(d[i + 1] - g) + Math.abs(d[i + 2] - b) < 40) n++;
      return n;
    };
    return { green: near([0x3a, 0xa6, 0x55]), blue: near([0x3a, 0x7b, 0xe0]) };
  });
  assert.ok(px.green > 100 && px.blue > 100, JSON.stringify(px));
  // The viewer draws, and the page stays responsive while it plays.
  await page.waitForTimeout(1500);
  const colours = await page.evaluate(() => {
    const canvas = document.querySelector('#rc-stage canvas');
    return { w: canvas.width, h: canvas.height };
  });
  assert.ok(colours.w > 100 && colours.h > 100);
  await page.locator('#rc-results').scrollIntoViewIfNeeded();
  await page.screenshot({ path: join(ROOT, 'docs/screenshot-reconstruction.png') });
  await site.screenshot('reconstruction');
  assert.deepEqual(site.errors, []);
});

test('the demo image (synthesized motions only): a base of its motions, a test motion reconstructed', { skip }, async () => {
  const { page } = site;
  await openImage(page, 'demo.sqlite');
  assert.equal(await page.inputValue('#rc-query'), "SELECT id FROM motion WHERE source = 'fewimu demo'");
  assert.equal(await jobWith(page, '#rc-build'), '');
  assert.match(await page.textContent('#rc-status'), /base “fewimu demo”: \d+ takes → \d+ clips/);
  await page.selectOption('#rc-setup', 'E');
  assert.equal(await jobWith(page, '#rc-run'), '');
  const cards = await page.$$eval('#rc-cards .an-card', (c) => Object.fromEntries(c.map((x) => [x.dataset.key, Number(x.dataset.value)])));
  for (const k of ['rms-olng', 'rms-gccmr']) assert.ok(Number.isFinite(cards[k]) && cards[k] > 0 && cards[k] < 60, `${k} = ${cards[k]}`);
  console.log(`# demo: ${await page.textContent('#rc-facts')}; RMS OLNG ${cards['rms-olng'].toFixed(1)} cm, GCCMR ${cards['rms-gccmr'].toFixed(1)} cm`);
  assert.deepEqual(site.errors, []);
});
