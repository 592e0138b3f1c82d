// End-to-end tests of the built site (web/dist) in headless Chromium, served from a
// sub-path as a static host would.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { openSite, appReady, ROOT, defaultKeywordCount } from './harness.mjs';

const BASE = '/deep/sub/path/fewimu/';
let site;

before(async () => {
  site = await openSite({ base: BASE });
  await site.page.goto(site.url);
  assert.equal(await appReady(site.page), 'true', `the app did not start: ${await site.page.textContent('#status')}`);
});

after(async () => {
  await site?.close();
});

test('the page loads from a sub-path with no console errors and no foreign requests', async () => {
  assert.deepEqual(site.errors, []);
  const status = await site.page.textContent('#status');
  assert.match(status, /^fewimu 0\.1\.0 · SQLite 3\.\d+\.\d+/);
  for (const url of site.requests) assert.ok(url.startsWith(site.url), `request outside the app's origin and path: ${url}`);
  const kinds = site.requests.map((u) => u.split('?')[0].split('.').pop());
  assert.ok(kinds.filter((k) => k === 'wasm').length >= 2, `both wasm modules load: ${site.requests.join(', ')}`);
});

test('the page declares a strict Content Security Policy', async () => {
  const csp = await site.page.getAttribute('meta[http-equiv="Content-Security-Policy"]', 'content');
  assert.match(csp, /default-src 'self'/);
  assert.match(csp, /script-src 'self' 'wasm-unsafe-eval'/);
  assert.match(csp, /connect-src 'self'/);
  assert.doesNotMatch(csp, /https?:|\*/, 'no remote origins');
});

test('the wasm pre-processing returns the analytic answer through the worker', async () => {
  // acc = (0, 0, g + A sin 2πft) at 100 Hz. At 25 Hz after a 5-sample moving average,
  // â = A·G·sin 2πft with G the moving average's gain at f (resampling passes 1 Hz).
  const out = await site.page.evaluate(async () => {
    const g = 9.80665, A = 1.5, f = 1.0, n = 1000;
    const acc = new Float32Array(3 * n);
    for (let i = 0; i < n; i++) acc[3 * i + 2] = g + A * Math.sin((2 * Math.PI * f * i) / 100);
    const dyn = await window.fewimu.bridge.call('preprocessAcc', { acc, rateInHz: 100 }, { transfer: [acc.buffer] });
    return Array.from(dyn);
  });
  assert.equal(out.length, 250);
  const gain = Math.sin((5 * Math.PI * 1) / 25) / (5 * Math.sin(Math.PI / 25));
  for (let k = 25; k < 225; k++) {
    const want = 1.5 * gain * Math.sin((2 * Math.PI * k) / 25);
    assert.ok(Math.abs(out[k] - want) < 3e-3, `sample ${k}: ${out[k]} vs ${want}`);
  }
});

test('a wasm error arrives in the page as an Error naming the function and the cause', async () => {
  const err = await site.page.evaluate(() =>
    window.fewimu.bridge.call('preprocessAcc', { acc: new Float32Array(4), rateInHz: 100 }).then(
      () => null,
      (e) => ({ name: e.name, message: e.message, isError: e instanceof Error }),
    ),
  );
  assert.deepEqual(err, { name: 'Error', message: 'preprocessAcc: 4 values do not make whole frames of 3 channels', isError: true });
  const bad = await site.page.evaluate(() => window.fewimu.bridge.call('preprocessAcc', { acc: new Float32Array(30), rateInHz: -5 }).catch((e) => e.message));
  assert.equal(bad, 'preprocessAcc: rate_in_hz must be a finite rate > 0 Hz, got -5');
});

test('the sql.js database is created from schema/ and answers queries', async () => {
  const res = await site.page.evaluate(() =>
    window.fewimu.bridge.call('sql', {
      sql: "SELECT keyword FROM keywords WHERE parent_id = (SELECT id FROM keywords WHERE keyword = 'locomotion') ORDER BY keyword",
    }),
  );
  assert.deepEqual(res.statements[0].rows.map((r) => r[0]), ['hop', 'jump', 'run', 'walk']);
  // Every table of every schema file exists (the files that create tables, in name order).
  const { readdirSync } = await import('node:fs');
  const files = readdirSync(join(ROOT, 'schema')).filter((f) => f.endsWith('.sql')).sort();
  const schema = files
    .map((f) => readFileSync(join(ROOT, 'schema', f), 'utf8'))
    .filter((sql) => /CREATE TABLE IF NOT EXISTS/.test(sql))
    .join('\n');
  assert.ok(files.length > 2 && schema.includes('CREATE TABLE IF NOT EXISTS amc_data'), files.join(','));
  const want = [...schema.matchAll(/CREATE TABLE IF NOT EXISTS (\w+)/g)].map((m) => m[1]).sort();
  const tables = await site.page.evaluate(() => window.fewimu.bridge.call('tables'));
  assert.deepEqual(tables.map((t) => t.name).sort(), want);
});

test('the SQL console shows results and names the failing statement and line', async () => {
  const { page } = site;
  await page.click('a[data-section="library"]');
  await page.click('button:has-text("Run")');
  await page.waitForSelector('.results table');
  const cells = await page.$$eval('.results td', (tds) => tds.map((td) => td.textContent));
  assert.ok(cells.includes('walk sideways') && cells.includes('locomotion'), cells.join(','));
  await site.screenshot('library');
  await page.fill('textarea.sql', "SELECT 1;\n\nSELEC keyword FROM keywords;");
  await page.click('button:has-text("Run")');
  const error = await page.waitForSelector('.results .error');
  assert.match(await error.textContent(), /^SQL error in statement 2 \(line 3\): near "SELEC": syntax error/);
  await page.fill('textarea.sql', 'SELECT * FROM no_such_table;');
  await page.keyboard.press('Control+Enter');
  await page.waitForFunction(() => document.querySelector('.results .error')?.textContent.includes('no_such_table'));
  assert.match(await page.textContent('.results .error'), /statement 1 \(line 1\): no such table: no_such_table/);
});

test('a request cancelled while queued never runs and rejects with AbortError', async () => {
  const out = await site.page.evaluate(async () => {
    const { bridge } = window.fewimu;
    const before = await bridge.call('stats');
    const slow = bridge.call('sql', { sql: 'WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c WHERE x < 2000000) SELECT count(*) FROM c' });
    const ctrl = new AbortController();
    const queued = bridge.call('sql', { sql: 'SELECT 1' }, { signal: ctrl.signal });
    ctrl.abort();
    const [slowResult, queuedResult] = await Promise.allSettled([slow, queued]);
    const after = await bridge.call('stats');
    return {
      count: slowResult.value?.statements[0].rows[0][0],
      queued: queuedResult.status === 'rejected' ? queuedResult.reason.name : 'fulfilled',
      skipped: after.skippedCancelled - before.skippedCancelled,
    };
  });
  assert.deepEqual(out, { count: 2000000, queued: 'AbortError', skipped: 1 });
});

test('the three.js canvas shows the skeleton computed in wasm, and it moves', async () => {
  const { page } = site;
  await page.click('a[data-section="viewer"]');
  await page.waitForTimeout(300);
  const stats = await page.evaluate(() => window.fewimu.sections.viewer.pixelStats());
  assert.ok(stats.width > 300 && stats.height > 200, JSON.stringify(stats));
  assert.ok(stats.boneLike > 1000, `skeleton pixels: ${JSON.stringify(stats)}`);
  const pixels = stats.width * stats.height;
  assert.ok(stats.nonBackground > pixels * 0.2 && stats.nonBackground < pixels * 0.85, `floor, figure and sky: ${JSON.stringify(stats)}`);
  const joints = await page.evaluate(() => window.fewimu.sections.viewer.motion.joints);
  assert.equal(joints, 21);
  const f0 = await page.evaluate(() => window.fewimu.sections.viewer.frame);
  await page.waitForTimeout(400);
  const f1 = await page.evaluate(() => window.fewimu.sections.viewer.frame);
  assert.notEqual(f0, f1, 'playback advances');
  await site.screenshot('viewer');
});

test('the viewer survives a lost WebGL context and a resize', async () => {
  const { page } = site;
  await page.evaluate(() => {
    window.__lose = window.fewimu.sections.viewer.renderer.getContext().getExtension('WEBGL_lose_context');
    window.__lose.loseContext();
  });
  await page.waitForSelector('.stage[data-context="lost"]');
  await page.evaluate(() => window.__lose.restoreContext());
  await page.waitForSelector('.stage[data-context="ok"]');
  await page.setViewportSize({ width: 700, height: 520 });
  await page.waitForTimeout(300);
  // Full quality, so the counts do not depend on the automatic downgrade SwiftShader
  // triggers; the drawing buffer follows the stage's new size.
  await page.evaluate(() => window.fewimu.sections.viewer.setQuality('high'));
  await page.waitForTimeout(100);
  const stats = await page.evaluate(() => window.fewimu.sections.viewer.pixelStats());
  const stageWidth = await page.evaluate(() => document.querySelector('#viewer .stage').clientWidth);
  assert.ok(stageWidth > 300 && stageWidth < 700, `stage ${stageWidth}px`);
  assert.equal(stats.width, stageWidth);
  assert.ok(stats.boneLike > 500, `skeleton drawn again: ${JSON.stringify(stats)}`);
  assert.ok(stats.nonBackground < stats.width * stats.height * 0.93, `the sky is background again: ${JSON.stringify(stats)}`);
  await site.screenshot('viewer-after-context-loss');
  await page.setViewportSize({ width: 1200, height: 750 });
});

test('it is an installable PWA: manifest with icons, service worker in control', async () => {
  const { page } = site;
  const manifest = await page.evaluate(async () => {
    const href = document.querySelector('link[rel="manifest"]').href;
    const m = await (await fetch(href)).json();
    const icons = await Promise.all(m.icons.map(async (i) => {
      const r = await fetch(new URL(i.src, href));
      return { sizes: i.sizes, ok: r.ok, type: r.headers.get('content-type'), bytes: (await r.arrayBuffer()).byteLength };
    }));
    return { display: m.display, start_url: m.start_url, icons };
  });
  assert.equal(manifest.display, 'standalone');
  assert.equal(manifest.start_url, './');
  for (const size of ['192x192', '512x512']) {
    const icon = manifest.icons.find((i) => i.sizes === size);
    assert.ok(icon?.ok && icon.type === 'image/png' && icon.bytes > 500, `${size} icon: ${JSON.stringify(icon)}`);
  }
  const sw = await page.evaluate(async () => {
    const reg = await navigator.serviceWorker.ready;
    return { scope: reg.scope, state: reg.active?.state };
  });
  assert.equal(sw.scope, site.url);
  assert.equal(sw.state, 'activated');
});

test('after one visit the app reloads and works with the network off', async () => {
  const { page, context } = site;
  await page.waitForFunction(() => navigator.serviceWorker.controller !== null, null, { timeout: 30_000 }).catch(async () => {
    await page.reload(); // the first visit installs; the reload comes under the worker's control
    await appReady(page);
  });
  await context.setOffline(true);
  try {
    const errorsBefore = site.errors.length;
    await page.reload();
    assert.equal(await appReady(page), 'true');
    assert.match(await page.textContent('#status'), /offline/);
    const n = await page.evaluate(() => window.fewimu.bridge.call('sql', { sql: 'SELECT count(*) FROM keywords' }).then((r) => r.statements[0].rows[0][0]));
    assert.equal(n, await defaultKeywordCount());
    const stats = await page.evaluate(() => {
      window.fewimu.sections.viewer.setQuality('high');
      return window.fewimu.sections.viewer.pixelStats();
    });
    assert.ok(stats.boneLike > 1000, JSON.stringify(stats));
    assert.deepEqual(site.errors.slice(errorsBefore), []);
    await site.screenshot('offline-reload');
  } finally {
    await context.setOffline(false);
  }
});
