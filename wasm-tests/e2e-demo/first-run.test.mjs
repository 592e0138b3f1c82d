// The first five minutes: what a visitor of the static page gets — a fresh clone built
// with no shared data, so the app holds only the demo image — and each view's main action
// on it, with FEWIMU_DATA unset (`scripts/test.sh e2e-demo` builds the site with
// scripts/build-demo-site.sh and runs this file). Library: a saved query, its result
// played. Viewer: search, load, play. Sensors: a demo recording replayed as Xbus at ×1 and
// as line protocol as fast as possible → three sensors on their sites, the live pose,
// contacts and a biometrics estimate from the image's stored base and model. Analysis: a
// demo recording → contacts. Biometrics: a demo subject estimated by the stored model.
// Reconstruction: build a base → reconstruct. Also the first load: time to interactive
// (cold and warm cache) and the bytes transferred, and the wasm's size budget. Writes
// docs/screenshot-demo-*.png and wasm-tests/artifacts/first-load.json.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync, statSync, writeFileSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { join } from 'node:path';
import { openSite, appReady, ROOT, ARTIFACTS } from '../e2e/harness.mjs';

const SITE = join(ROOT, 'target/demo-site/dist');
const WASM = join(ROOT, 'pkg/fewimu_bg.wasm');
/** The wasm budget of the README: 2.125 MiB raw, 830 KiB gzipped (raised from 2 MiB /
 * 800 KiB when the subject-wise biometrics and the site maps took the module to
 * 2,093 / 810 KiB; a size pass is due before it is raised again). */
const WASM_MAX_BYTES = 2176 * 1024;
const WASM_MAX_GZIP_BYTES = 830 * 1024;

let site;
const until = (page, fn, arg, timeout = 120_000) => page.waitForFunction(fn, arg, { timeout });
const shot = (page, name) => page.screenshot({ path: join(ROOT, `docs/screenshot-demo-${name}.png`) });

before(async () => {
  assert.equal(process.env.FEWIMU_DATA, undefined, 'this stage runs as a fresh clone would: FEWIMU_DATA unset');
  assert.ok(existsSync(join(SITE, 'index.html')), `${SITE} is not built: run scripts/build-demo-site.sh`);
  site = await openSite({ dir: SITE, viewport: { width: 1400, height: 900 } });
});

after(async () => {
  await site?.close();
});

test('the site holds the demo image only, with its stored knowledge base and biometrics model', () => {
  const index = JSON.parse(readFileSync(join(SITE, 'db/index.json'), 'utf8'));
  assert.deepEqual(index.map((e) => e.file), ['demo.sqlite']);
  assert.equal(index[0].synthesized, true);
});

test('first load: time to interactive, cold and warm, and the bytes transferred; the wasm within its budget', async () => {
  const raw = statSync(WASM).size;
  const gz = gzipSync(readFileSync(WASM), { level: 9 }).length;
  assert.ok(raw <= WASM_MAX_BYTES, `the wasm is ${raw} bytes raw, over ${WASM_MAX_BYTES}`);
  assert.ok(gz <= WASM_MAX_GZIP_BYTES, `the wasm is ${gz} bytes gzipped, over ${WASM_MAX_GZIP_BYTES}`);
  const { browser, url, server } = site;
  // Bytes as the server sent them (the page, its workers and the service worker alike).
  let bytes = 0;
  let requests = 0;
  const count = (req, res) => {
    const socket = res.socket;
    const before = socket?.bytesWritten ?? 0;
    res.on('finish', () => {
      bytes += (socket?.bytesWritten ?? before) - before;
      requests++;
    });
  };
  server.on('request', count);
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  const load = async (again) => {
    bytes = 0;
    requests = 0;
    // A reload (the same URL with a hash would navigate within the document).
    if (again) await page.reload();
    else await page.goto(`${url}#library`);
    assert.equal(await appReady(page), 'true');
    // Interactive: the shell, the wasm and the demo image are ready (the app's own flag).
    const tti = await page.evaluate(() => performance.now());
    const atReady = { transferredBytes: bytes, requests };
    await page.waitForTimeout(300);
    return { ttiMs: Math.round(tti), ...atReady };
  };
  const cold = await load(false);
  // The service worker precaches in the background; warm = every file from its cache.
  await page.evaluate(() => navigator.serviceWorker.ready);
  await page.waitForTimeout(3000);
  const warm = await load(true);
  await context.close();
  server.off('request', count);
  const figures = { cold, warm, wasmBytes: raw, wasmGzipBytes: gz };
  writeFileSync(join(ARTIFACTS, 'first-load.json'), JSON.stringify(figures, null, 2));
  console.log(`# first load on localhost: cold ${cold.ttiMs} ms to interactive, ${(cold.transferredBytes / 1e6).toFixed(2)} MB in ${cold.requests} requests; warm ${warm.ttiMs} ms, ${(warm.transferredBytes / 1e3).toFixed(0)} KB; wasm ${(raw / 2 ** 20).toFixed(2)} MiB raw, ${(gz / 1024).toFixed(0)} KiB gzipped`);
  assert.ok(cold.transferredBytes > raw / 2, 'the cold load fetched the wasm');
  assert.ok(warm.transferredBytes < cold.transferredBytes / 4, `the warm load comes from the caches: ${warm.transferredBytes} of ${cold.transferredBytes} bytes`);
});

test('Library: a saved query runs on the demo image and its result plays in the viewer', async () => {
  const { page } = site;
  await page.goto(`${site.url}#library`);
  assert.equal(await appReady(page), 'true');
  assert.match(await page.textContent('#db-info'), /demo\.sqlite/);
  await page.selectOption('#query-saved', 'motions_of_event');
  await page.fill('#query-params input[name="event"]', 'walk');
  await page.click('.query-panel button:has-text("Run")');
  await until(page, () => /rows 1–\d+ of \d+/.test(document.querySelector('.results .range')?.textContent ?? ''));
  const rows = await page.locator('.results tbody tr').count();
  assert.ok(rows >= 10, `walks of the demo: ${rows}`);
  await shot(page, 'library');
  await page.click('.results .play-result');
  await until(page, () => location.hash === '#viewer' && Number(document.querySelector('#viewer').dataset.loaded) >= 1 && !document.querySelector('#viewer').dataset.loading, null, 60_000);
  assert.match(await page.textContent('#pl-legend'), /demo_/);
  assert.deepEqual(site.errors, []);
});

test('Viewer: search the demo motions, load two, play', async () => {
  const { page } = site;
  await page.click('a[data-section="viewer"]');
  await until(page, () => [...document.querySelectorAll('#ps-source option')].some((o) => o.value === 'fewimu demo'));
  await page.fill('#ps-actor', 'demo-185cm');
  await page.fill('#ps-event', 'locomotion');
  await page.selectOption('#ps-source', 'fewimu demo');
  await page.fill('#ps-number', '');
  await page.evaluate(() => (document.querySelector('#ps-info').textContent = ''));
  await page.click('#player-search button[type="submit"]');
  await until(page, () => !['', 'searching…'].includes(document.querySelector('#ps-info').textContent));
  const found = await page.$$eval('#ps-results li .ps-name', (els) => els.map((e) => e.textContent));
  assert.ok(found.length >= 6 && found.every((n) => /185cm/.test(n)), found.join(', '));
  const boxes = page.locator('#ps-results li input[type="checkbox"]');
  await boxes.nth(0).check();
  await boxes.nth(1).check();
  await page.click('#ps-load');
  await until(page, () => document.querySelector('#viewer').dataset.loaded === '2' && !document.querySelector('#viewer').dataset.loading, null, 60_000);
  const t0 = await page.evaluate(() => window.fewimu.sections.viewer.timeS);
  await page.waitForTimeout(600);
  const t1 = await page.evaluate(() => window.fewimu.sections.viewer.timeS);
  assert.notEqual(t0, t1, 'playback advances');
  await shot(page, 'viewer');
  assert.deepEqual(site.errors, []);
});

/** Replays the Sensors view's default recording; resolves with the view's state. */
async function replay(page, { protocol, speed }) {
  await page.selectOption('#ss-replay-protocol', protocol);
  await page.selectOption('#ss-replay-speed', speed);
  await page.click('#ss-replay');
  await until(page, () => document.querySelector('#sensors').dataset.replay && window.fewimu.sections.sensors.sensors.length === 3, null, 60_000);
  return page.evaluate(() => window.fewimu.sections.sensors.sensors.map((s) => ({ id: s.id, site: s.site })).sort((a, b) => a.site.localeCompare(b.site)));
}

test('Sensors: a demo walk replayed as Xbus at ×1 and as line protocol: three sensors on their sites, live pose, contacts, biometrics', async () => {
  const { page } = site;
  await page.click('a[data-section="sensors"]');
  // The stored base and model are chosen by themselves.
  await until(page, () => document.querySelector('#ss-base').value !== '' && document.querySelector('#sensors').dataset.model, null, 60_000);
  assert.match(await page.inputValue('#ss-base'), /^demo/);
  assert.match(await page.textContent('#ss-bio'), /synthesized/);
  // The replay offers a take the base has not seen (the held-out subject).
  await until(page, () => document.querySelector('#ss-replay-note').dataset.inBase === 'false');
  const take = await page.$eval('#ss-replay-source', (s) => s.selectedOptions[0].textContent);
  assert.match(take, /^demo_walk_174cm_.*3 sensors/);
  assert.match(await page.textContent('#ss-replay-note'), /has not seen this take/);

  const xbus = await replay(page, { protocol: 'xbus', speed: '1' });
  assert.deepEqual(xbus.map((s) => s.site), ['lwrist', 'rwrist', 'trunk']);
  await until(page, () => document.querySelector('#sensors').dataset.pose === 'true', null, 30_000);
  // Steps become final seconds after their samples (the stream's latency); when the
  // replay ends, the trunk's stream is finished, so every step of the 10 s walk is final.
  await until(page, () => document.querySelector('#sensors').dataset.replay === 'done', null, 60_000);
  await until(page, () => Number(document.querySelector('#sensors').dataset.steps) >= 8, null, 30_000);
  await until(page, () => document.querySelector('#sensors').dataset.biometrics === 'true', null, 30_000);
  const bio = await page.$$eval('#ss-bio .an-card', (c) => c.map((x) => `${x.dataset.key}: ${x.querySelector('.an-card-value').textContent}`));
  assert.equal(bio.length, 3, bio.join(' | '));
  console.log(`# demo replay ×1 (Xbus): sensors ${xbus.map((s) => `${s.id}@${s.site}`).join(', ')}; steps ${await page.evaluate(() => document.querySelector('#sensors').dataset.steps)}; biometrics ${bio.join(', ')}`);
  await page.waitForTimeout(1500);
  await shot(page, 'sensors');
  const framesBefore = await page.evaluate(() => window.fewimu.sections.sensors.totalFrames);

  const line = await replay(page, { protocol: 'line', speed: 'Infinity' });
  assert.deepEqual(line.map((s) => s.site), ['lwrist', 'rwrist', 'trunk']);
  await until(page, () => document.querySelector('#sensors').dataset.replay === 'done', null, 60_000);
  await until(page, (n) => window.fewimu.sections.sensors.totalFrames - n >= 200, framesBefore, 60_000);
  assert.equal(await page.evaluate(() => document.querySelector('#sensors').dataset.pose), 'true');
  const alerts = await page.textContent('#ss-alert');
  assert.doesNotMatch(alerts, /cannot be sent|restarted/, alerts);
  assert.deepEqual(site.errors, []);
});

test('Analysis: one click analyses a demo lower-trunk recording: contacts and steps', async () => {
  const { page } = site;
  await page.click('a[data-section="analysis"]');
  await until(page, () => document.querySelector('#an-first-run'));
  await page.evaluate(() => (document.querySelector('#analysis').dataset.state = 'waiting'));
  await page.click('#an-first-run');
  await until(page, () => ['ready', 'error'].includes(document.querySelector('#analysis').dataset.state));
  assert.equal(await page.evaluate(() => document.querySelector('#analysis').dataset.state), 'ready', await page.textContent('#an-error'));
  const steps = await page.evaluate(() => window.fewimu.sections.analysis.result.summary.steps);
  assert.ok(steps >= 8, `steps in a 10 s demo walk: ${steps}`);
  await page.waitForTimeout(500);
  await shot(page, 'analysis');
  assert.deepEqual(site.errors, []);
});

test('Biometrics: the stored synthetic model estimates a demo subject it was not trained on', async () => {
  const { page } = site;
  await page.click('a[data-section="biometrics"]');
  await until(page, () => document.querySelector('#bm-first-run'), null, 60_000);
  const info = await page.textContent('#bm-model-info');
  assert.match(info, /Stored in the database/);
  assert.match(info, /synthesized subjects/);
  assert.match(info, /needs 20 or more/);
  assert.match(await page.textContent('#bm-first-run'), /demo-174cm/);
  await page.evaluate(() => (document.querySelector('#biometrics').dataset.state = 'waiting'));
  await page.click('#bm-first-run');
  await until(page, () => ['ready', 'error'].includes(document.querySelector('#biometrics').dataset.state));
  assert.equal(await page.evaluate(() => document.querySelector('#biometrics').dataset.state), 'ready', await page.textContent('#bm-error'));
  const gender = await page.$eval('#bm-estimate [data-key="gender"]', (el) => el.dataset.value);
  assert.ok(['female', 'male'].includes(gender), gender);
  assert.match(await page.textContent('#bm-estimate [data-key="height_cm"]'), /^height\d+ cm/);
  await page.waitForTimeout(500);
  await shot(page, 'biometrics');
  assert.deepEqual(site.errors, []);
});

test('Reconstruction: build a base of the demo motions, reconstruct a test motion', async () => {
  const { page } = site;
  await page.click('a[data-section="reconstruction"]');
  await until(page, () => document.querySelector('#reconstruction').dataset.loaded === 'true', null, 60_000);
  const stored = await page.$$eval('#rc-base option', (o) => o.map((x) => x.value));
  assert.ok(stored.some((v) => /^demo/.test(v)), `the stored base is offered: ${stored}`);
  await page.click('#rc-build');
  await until(page, () => !document.querySelector('#reconstruction').dataset.job, null, 300_000);
  assert.equal(await page.isHidden('#rc-error'), true, await page.textContent('#rc-error'));
  assert.match(await page.textContent('#rc-status'), /base “fewimu demo”: \d+ takes → \d+ clips/);
  await page.click('#rc-run');
  await until(page, () => !document.querySelector('#reconstruction').dataset.job, null, 300_000);
  assert.equal(await page.isHidden('#rc-error'), true, await page.textContent('#rc-error'));
  const cards = await page.$$eval('#rc-cards .an-card', (c) => Object.fromEntries(c.map((x) => [x.dataset.key, Number(x.dataset.value)])));
  for (const k of ['rms-olng', 'rms-gccmr']) assert.ok(Number.isFinite(cards[k]) && cards[k] > 0 && cards[k] < 60, `${k} = ${cards[k]}`);
  console.log(`# demo reconstruction: RMS OLNG ${cards['rms-olng'].toFixed(1)} cm, GCCMR ${cards['rms-gccmr'].toFixed(1)} cm`);
  await page.locator('#rc-results').scrollIntoViewIfNeeded();
  await shot(page, 'reconstruction');
  assert.deepEqual(site.errors, []);
});
