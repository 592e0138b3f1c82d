// End-to-end tests of the motion database in the browser: database images from
// db/index.json, switching, the copy kept in this browser (OPFS and IndexedDB),
// download, the query console (saved queries with parameters, paging, EXPLAIN, errors,
// cancel) and import by drag and drop. The site is a temporary copy of web/dist with two
// tiny images made here with sql.js under Node from the schema of the wasm package, so
// every expected number is computed independently of the app.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { cpSync, existsSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import initSqlJs from 'sql.js';
import { openSite, appReady, ROOT } from './harness.mjs';

const BASE = '/db/sub/path/';
const DATA = resolve(process.env.FEWIMU_DATA ?? join(ROOT, '../shared/data'));
const HAVE_DATA = existsSync(DATA);
const DOCS = join(ROOT, 'docs');
const SLOW = 'WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c WHERE x < 1000000000) SELECT count(*) FROM c';
/** motion i is annotated with KEYWORDS[i % 5] (ids of schema/010_keywords_seed.sql) */
const KEYWORDS = [2, 3, 14, 9, 10];
const MOTIONS_A = 250;
const MOTIONS_B = 7;

let SQL;
let fewimu;
let site;
let dir;
const images = {};

function makeImage(motions, synthesized, label) {
  const db = new SQL.Database();
  db.exec(fewimu.schemaSql());
  db.exec('BEGIN');
  db.run("INSERT INTO actors (id, name, gender) VALUES (1, 'bd', 'M'), (2, 'mm', 'F'), (3, 'tr', 'M')");
  for (let i = 0; i < motions; i++) {
    db.run('INSERT INTO motion (id, name, file_type, source, synthesized) VALUES (?, ?, ?, ?, ?)', [i + 1, `${label}_${String(i).padStart(3, '0')}`, 'amc', 'HDM05', synthesized ? 1 : 0]);
    db.run('INSERT INTO actors_motion (actors_id, motion_id) VALUES (?, ?)', [1 + (i % 3), i + 1]);
    db.run("INSERT INTO annotations (annotator, timestamp, startframe, endframe, motion_id, keyword_id) VALUES ('test', '2024-01-01T00:00:00Z', 0, 99, ?, ?)", [i + 1, KEYWORDS[i % 5]]);
  }
  db.exec('COMMIT');
  const bytes = db.export();
  db.close();
  return bytes;
}

/** Motions annotated with `keyword` or any keyword below it, walked here in JS (not with
 * the saved query's recursive CTE). */
function motionsUnder(bytes, keyword) {
  const db = new SQL.Database(bytes);
  const kw = db.exec('SELECT id, keyword, parent_id FROM keywords')[0].values;
  const root = kw.find((k) => k[1] === keyword);
  const ids = new Set(root ? [root[0]] : []);
  for (let grew = true; grew; ) {
    grew = false;
    for (const [id, , parent] of kw) if (ids.has(parent) && !ids.has(id)) ids.add(id), (grew = true);
  }
  const ann = db.exec('SELECT motion_id, keyword_id FROM annotations')[0].values;
  db.close();
  return new Set(ann.filter(([, k]) => ids.has(k)).map(([m]) => m)).size;
}

function tableCounts(bytes) {
  const db = new SQL.Database(bytes);
  const names = db.exec("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name")[0].values.map((r) => r[0]);
  const counts = Object.fromEntries(names.map((n) => [n, db.exec(`SELECT count(*) FROM "${n}"`)[0].values[0][0]]));
  db.close();
  return counts;
}

const count = (sql) => site.page.evaluate((q) => window.fewimu.bridge.call('sql', { sql: q }).then((r) => r.statements[0].rows[0][0]), sql);
const dbInfo = () => site.page.textContent('#db-info');

async function runInConsole(sql) {
  const { page } = site;
  await page.fill('textarea.sql', sql);
  await page.click('.query-panel button:has-text("Run")');
  await page.waitForFunction(() => document.querySelector('#query-cancel').disabled && !/^running/.test(document.querySelector('.results').textContent));
}

async function shot(name, viewport = { width: 1280, height: 1000 }) {
  const { page } = site;
  const old = page.viewportSize();
  await page.setViewportSize(viewport);
  await page.waitForTimeout(150);
  await page.screenshot({ path: join(DOCS, name) });
  await site.screenshot(name.replace(/\.png$/, ''));
  await page.setViewportSize(old);
}

before(async () => {
  SQL = await initSqlJs();
  fewimu = await import(join(ROOT, 'pkg/node.js'));
  dir = mkdtempSync(join(tmpdir(), 'fewimu-db-site-'));
  cpSync(join(ROOT, 'web/dist'), dir, { recursive: true });
  rmSync(join(dir, 'db'), { recursive: true, force: true });
  mkdirSync(join(dir, 'db'));
  images.a = makeImage(MOTIONS_A, true, 'tiny_a');
  images.b = makeImage(MOTIONS_B, false, 'tiny_b');
  writeFileSync(join(dir, 'db/tiny-a.sqlite'), images.a);
  writeFileSync(join(dir, 'db/tiny-b.sqlite'), images.b);
  writeFileSync(join(dir, 'db/index.json'), JSON.stringify([
    { file: 'tiny-a.sqlite', title: 'Tiny A (test, synthesized)', synthesized: true, bytes: images.a.length },
    { file: 'tiny-b.sqlite', title: 'Tiny B (test)', synthesized: false, bytes: images.b.length },
  ]));
  site = await openSite({ dir, base: BASE, viewport: { width: 1280, height: 900 } });
  await site.page.goto(`${site.url}#library`);
  assert.equal(await appReady(site.page), 'true', `the app did not start: ${await site.page.textContent('#status')}`);
});

after(async () => {
  await site?.close();
  if (dir) rmSync(dir, { recursive: true, force: true });
});

test('the app opens the first image of db/index.json and says what it is', async () => {
  const info = await dbInfo();
  assert.match(info, /Tiny A \(test, synthesized\)/);
  assert.match(info, /tiny-a\.sqlite/);
  assert.match(info, /synthesized motions/);
  assert.match(info, /\d+(\.\d)? KB/, 'the size');
  assert.match(info, /250 motions/);
  assert.equal(await site.page.inputValue('#db-select'), 'tiny-a.sqlite');
  assert.equal(await count('SELECT count(*) FROM motion'), MOTIONS_A);
  assert.equal(await site.page.isVisible('#db-note'), false, 'nothing restored on a first visit');
  const fetched = site.requests.filter((u) => u.includes('/db/'));
  assert.ok(fetched.some((u) => u.startsWith(`${site.url}db/index.json`)) && fetched.some((u) => u === `${site.url}db/tiny-a.sqlite`), `fetched relative to the page: ${fetched.join(', ')}`);
});

test('the selector switches images and to an empty database', async () => {
  const { page } = site;
  await page.selectOption('#db-select', 'tiny-b.sqlite');
  await page.waitForFunction(() => document.querySelector('#db-info').textContent.includes('Tiny B'));
  assert.match(await dbInfo(), /recorded motions/);
  assert.equal(await count('SELECT count(*) FROM motion'), MOTIONS_B);
  assert.equal(await count('SELECT sum(synthesized) FROM motion'), 0);
  assert.match(await page.textContent('.tables'), /motion7/, 'the table list follows');
  await page.selectOption('#db-select', '');
  await page.waitForFunction(() => document.querySelector('#db-info').textContent.includes('Empty database'));
  assert.equal(await count('SELECT count(*) FROM motion'), 0);
  assert.equal(await count('SELECT count(*) FROM keywords'), 15, 'the schema with its seed');
  await page.selectOption('#db-select', 'tiny-a.sqlite');
  await page.waitForFunction(() => document.querySelector('#db-info').textContent.includes('Tiny A'));
  assert.equal(await count('SELECT count(*) FROM motion'), MOTIONS_A);
});

test('a saved query fills the editor and a parameter form; Run binds the values and pages the result', async () => {
  const { page } = site;
  const names = await page.$$eval('#query-saved option', (os) => os.map((o) => o.value).filter(Boolean));
  const saved = fewimu.savedQueries();
  const printed = fewimu.dissertationQueries().map((q) => `dissertation:${q.id}`);
  assert.deepEqual(names.sort(), [...saved.map((q) => q.name), ...printed].sort(), 'every saved query and every query of the dissertation is offered');
  await page.selectOption('#query-saved', 'motions_of_event');
  const q = saved.find((s) => s.name === 'motions_of_event');
  assert.equal(await page.inputValue('textarea.sql'), q.sql);
  assert.equal(await page.inputValue('#query-params input[name="event"]'), q.params[0].default);
  await page.fill('#query-params input[name="event"]', 'locomotion');
  await page.click('.query-panel button:has-text("Run")');
  const want = motionsUnder(images.a, 'locomotion');
  assert.ok(want > 100 && want < 200, `two pages: ${want}`);
  await page.waitForFunction((n) => document.querySelector('.results .range')?.textContent === `rows 1–100 of ${n}`, want);
  assert.equal(await page.locator('.results tbody tr').count(), 100);
  assert.match(await page.textContent('.results'), /\d+\.\d ms/, 'execution time');
  assert.match(await page.textContent('.results .bound'), /\?1 = "locomotion"/, 'the value was bound, not pasted');
  await page.click('.results button:has-text("Next")');
  await page.waitForFunction((n) => document.querySelector('.results .range')?.textContent === `rows 101–${n} of ${n}`, want);
  assert.equal(await page.locator('.results tbody tr').count(), want - 100);
  assert.equal(await page.isDisabled('.results button:has-text("Next")'), true);
  await page.click('.results button:has-text("Previous")');
  await page.waitForFunction((n) => document.querySelector('.results .range')?.textContent === `rows 1–100 of ${n}`, want);
  // Another value: the default ('jog' is no keyword of the tiny image) and 'sports'.
  await page.fill('#query-params input[name="event"]', 'sports');
  await page.keyboard.press('Enter');
  const sports = motionsUnder(images.a, 'sports');
  await page.waitForFunction((n) => document.querySelector('.results .range')?.textContent === `rows 1–${n} of ${n}`, sports);
  // A query of the dissertation as printed: no parameters, its names, the same answer.
  await page.selectOption('#query-saved', 'dissertation:human-2');
  const human2 = fewimu.dissertationQueries().find((q) => q.id === 'human-2');
  assert.equal(await page.inputValue('textarea.sql'), human2.sql);
  assert.equal(await page.isHidden('#query-params'), true, 'no parameter form');
  await page.click('.query-panel button:has-text("Run")');
  const keywords = await count('SELECT count(*) FROM keywords');
  await page.waitForFunction((n) => document.querySelector('.results .range')?.textContent === `rows 1–${Math.min(n, 100)} of ${n}`, keywords, { timeout: 10_000 })
    .catch(async (err) => assert.fail(`${keywords} keywords; the console says: ${await page.textContent('.results')} (${err.message})`));
  await page.selectOption('#query-saved', 'motions_of_event');
});

test('Explain shows the query plan as a tree with the same bound values', async () => {
  const { page } = site;
  await page.fill('#query-params input[name="event"]', 'locomotion');
  await page.click('.query-panel button:has-text("Run")');
  await page.waitForFunction(() => /^rows 1–100 of/.test(document.querySelector('.results .range')?.textContent ?? ''));
  await page.click('#query-explain');
  await page.waitForSelector('.plan .plan-tree li');
  const details = await page.$$eval('.plan .plan-tree li > .op', (els) => els.map((e) => e.textContent));
  assert.ok(details.some((d) => /^(SCAN|SEARCH) /.test(d)), details.join(' | '));
  assert.ok(await page.locator('.plan .plan-tree .plan-tree li').count() > 0, 'nested nodes (the CTE under its parent)');
  assert.match(await page.textContent('.results .range'), /^rows 1–100 of/, 'the results stay beside the plan');
  await shot('screenshot-query-console.png', { width: 1280, height: 1150 });
});

test('an SQL error is shown and the console keeps working', async () => {
  const { page } = site;
  await runInConsole('SELECT * FROM no_such_table');
  assert.match(await page.textContent('.results .error'), /^SQL error in statement 1 \(line 1\): no such table: no_such_table/);
  assert.equal(await page.inputValue('#query-saved'), '', 'typing other SQL leaves the saved query');
  await runInConsole('SELECT count(*) AS n FROM motion');
  assert.equal(await page.textContent('.results td'), String(MOTIONS_A));
});

test('Cancel stops a slow query: the page stays responsive, nothing committed is lost, the next query works', async () => {
  const { page } = site;
  await runInConsole("INSERT INTO actors (name) VALUES ('survives-cancel')");
  assert.match(await page.textContent('.results'), /1 row\(s\) changed · saved in this browser \(OPFS\)/);
  await page.fill('textarea.sql', SLOW);
  await page.click('.query-panel button:has-text("Run")');
  await page.waitForFunction(() => !document.querySelector('#query-cancel').disabled);
  // The main thread keeps running: timer ticks every 20 ms with no long gap.
  const maxGapMs = await page.evaluate(() => new Promise((done) => {
    const t0 = performance.now();
    let last = t0;
    let max = 0;
    const iv = setInterval(() => {
      const now = performance.now();
      max = Math.max(max, now - last);
      last = now;
      if (now - t0 > 1500) clearInterval(iv), done(max);
    }, 20);
  }));
  assert.ok(maxGapMs < 500, `longest main-thread gap ${maxGapMs} ms`);
  assert.match(await page.textContent('#query-clock'), /running \d+\.\d s/);
  assert.ok(await page.isDisabled('.query-panel button:has-text("Run")'));
  const t0 = Date.now();
  await page.click('#query-cancel');
  await page.waitForFunction(() => /cancelled · the worker was restarted/.test(document.querySelector('.results').textContent));
  assert.ok(Date.now() - t0 < 20_000, 'the new worker is up quickly');
  assert.equal(await page.evaluate(() => window.fewimu.bridge.restarts), 1);
  await runInConsole("SELECT count(*) FROM actors WHERE name = 'survives-cancel'");
  assert.equal(await page.textContent('.results td'), '1');
  assert.equal(await count('SELECT count(*) FROM motion'), MOTIONS_A);
});

test('the database persists across reloads; download gives the same bytes; discard returns to the image', async () => {
  const { page } = site;
  await page.reload();
  assert.equal(await appReady(page), 'true');
  await page.waitForSelector('#db-note:not([hidden])');
  assert.match(await page.textContent('#db-note'), /Restored from this browser \(OPFS\)/);
  assert.match(await dbInfo(), /Tiny A/);
  assert.equal(await count("SELECT count(*) FROM actors WHERE name = 'survives-cancel'"), 1);

  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#db-download')]);
  assert.equal(download.suggestedFilename(), 'fewimu-tiny-a-local.sqlite');
  const bytes = readFileSync(await download.path());
  const inNode = tableCounts(bytes);
  const inPage = Object.fromEntries((await page.evaluate(() => window.fewimu.bridge.call('tables'))).map((t) => [t.name, t.rows]));
  assert.deepEqual(inNode, inPage);
  assert.equal(inNode.actors, 4);

  // Switching away asks first; dismissed, nothing changes.
  page.once('dialog', (d) => d.dismiss());
  await page.selectOption('#db-select', 'tiny-b.sqlite');
  await page.waitForTimeout(300);
  assert.equal(await page.inputValue('#db-select'), 'tiny-a.sqlite');
  assert.equal(await count("SELECT count(*) FROM actors WHERE name = 'survives-cancel'"), 1);

  // The downloaded file opens again as a local file (kept in this browser at once).
  page.once('dialog', (d) => d.accept());
  await page.setInputFiles('.db-panel input[type="file"]', { name: 'mine.sqlite', mimeType: 'application/vnd.sqlite3', buffer: bytes });
  await page.waitForFunction(() => document.querySelector('#db-info').textContent.includes('mine.sqlite'));
  assert.match(await page.textContent('#db-select option:checked'), /mine\.sqlite \(local file\)/);
  assert.match(await page.textContent('#db-note'), /the file mine\.sqlite/);
  assert.equal(await count("SELECT count(*) FROM actors WHERE name = 'survives-cancel'"), 1);

  // An image of the previous schema opens migrated, and the Library says what was done.
  page.once('dialog', (d) => d.accept());
  const v1 = readFileSync(join(ROOT, 'crates/motiondb/tests/fixtures/schema_v1.sqlite'));
  await page.setInputFiles('.db-panel input[type="file"]', { name: 'old.sqlite', mimeType: 'application/vnd.sqlite3', buffer: v1 });
  await page.waitForFunction(() => document.querySelector('#db-info').textContent.includes('old.sqlite'));
  assert.match(await page.textContent('.db-panel .warn'), /old\.sqlite: migrated an image of schema version 1 .* columns renamed, \d+ sync frames converted to seconds, 2 frame blobs/);
  assert.equal(await count("SELECT count(*) FROM c3d_data d JOIN markers mk ON mk.id = d.marker_id WHERE d.c3d_file_id = 900 AND mk.label = 'RFHD'"), 2);

  page.once('dialog', (d) => d.accept());
  await page.click('#db-discard');
  await page.waitForSelector('#db-note', { state: 'hidden' });
  assert.match(await dbInfo(), /Tiny A/);
  assert.equal(await count("SELECT count(*) FROM actors WHERE name = 'survives-cancel'"), 0);
  assert.deepEqual(Object.fromEntries((await page.evaluate(() => window.fewimu.bridge.call('tables'))).map((t) => [t.name, t.rows])), tableCounts(images.a));
  await page.reload();
  assert.equal(await appReady(page), 'true');
  assert.equal(await page.isVisible('#db-note'), false);
  assert.equal(await count('SELECT count(*) FROM actors'), 3);
});

test('the choice of image is remembered, and IndexedDB keeps the copy where OPFS is not used', async () => {
  const { page } = site;
  await page.selectOption('#db-select', 'tiny-b.sqlite');
  await page.waitForFunction(() => document.querySelector('#db-info').textContent.includes('Tiny B'));
  await page.reload();
  assert.equal(await appReady(page), 'true');
  assert.match(await dbInfo(), /Tiny B/, 'reopened the image chosen last');
  assert.equal(await page.isVisible('#db-note'), false);

  await page.goto(`${site.url}?storage=indexeddb#library`);
  assert.equal(await appReady(page), 'true');
  await runInConsole("INSERT INTO actors (name) VALUES ('in-indexeddb')");
  assert.match(await page.textContent('.results'), /saved in this browser \(IndexedDB\)/);
  await page.reload();
  assert.equal(await appReady(page), 'true');
  assert.match(await page.textContent('#db-note'), /Restored from this browser \(IndexedDB\)/);
  assert.equal(await count("SELECT count(*) FROM actors WHERE name = 'in-indexeddb'"), 1);
  page.once('dialog', (d) => d.accept());
  await page.click('#db-discard');
  await page.waitForSelector('#db-note', { state: 'hidden' });

  await page.goto(`${site.url}#library`);
  assert.equal(await appReady(page), 'true');
  assert.match(await dbInfo(), /Tiny B/, 'OPFS still remembers its own choice');
  await page.selectOption('#db-select', 'tiny-a.sqlite');
  await page.waitForFunction(() => document.querySelector('#db-info').textContent.includes('Tiny A'));
});

test('folders in a drop are walked with their relative paths', async () => {
  const paths = await site.page.evaluate(async () => {
    const file = (name) => ({ name, isFile: true, isDirectory: false, file: (ok) => ok(new File(['x'], name)) });
    const dir = (name, ...batches) => ({
      name,
      isFile: false,
      isDirectory: true,
      createReader: () => {
        const queue = [...batches, []];
        return { readEntries: (ok) => setTimeout(() => ok(queue.shift()), 0) };
      },
    });
    const root = dir('hdm05', [dir('asf', [file('HDM_bd.asf')]), file('.DS_Store')], [dir('amc', [file('HDM_bd_01-01_01_120.amc')], [file('HDM_bd_01-01_02_120.amc')]), dir('.git', [file('HEAD')])]);
    const dt = { items: [{ kind: 'file', webkitGetAsEntry: () => root }, { kind: 'string' }] };
    const files = await window.fewimu.sections.library.database.collectDrop(dt);
    return files.map((f) => f.path);
  });
  assert.deepEqual(paths, ['hdm05/asf/HDM_bd.asf', 'hdm05/amc/HDM_bd_01-01_01_120.amc', 'hdm05/amc/HDM_bd_01-01_02_120.amc']);
});

/** Drops files (name → bytes) on the drop zone as a user's drag would, and waits until
 * that import has finished; returns the summary's text. */
async function drop(files) {
  const { page } = site;
  const before = Number((await page.getAttribute('#import-summary', 'data-finished')) ?? 0);
  const payload = Object.entries(files).map(([name, bytes]) => [name, Buffer.from(bytes).toString('base64')]);
  await page.evaluate((list) => {
    const dt = new DataTransfer();
    for (const [name, b64] of list) dt.items.add(new File([Uint8Array.from(atob(b64), (c) => c.charCodeAt(0))], name));
    const zone = document.querySelector('#import-drop');
    for (const type of ['dragenter', 'dragover', 'drop']) zone.dispatchEvent(new DragEvent(type, { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, payload);
  await page.waitForFunction((n) => Number(document.querySelector('#import-summary').dataset.finished ?? 0) > n, before, { timeout: 60_000 });
  return page.textContent('#import-summary');
}

const tableRows = async () => Object.fromEntries((await site.page.evaluate(() => window.fewimu.bridge.call('tables'))).map((t) => [t.name, t.rows]));

test('drag and drop imports ASF/AMC files: summary with rows per table, table counts change', async (t) => {
  if (!HAVE_DATA) {
    if (process.env.CI) assert.fail(`CI: the shared data is missing (${DATA})`);
    t.skip(`no shared data at ${DATA} (set FEWIMU_DATA)`);
    return;
  }
  const { page } = site;
  const before = await tableRows();
  const text = await drop({ '02.asf': readFileSync(join(DATA, 'cmu_asf_amc/02/02.asf')), '02_01.amc': readFileSync(join(DATA, 'cmu_asf_amc/02/02_01.amc')) });
  assert.match(text, /2 file\(s\) imported · 0 duplicate\(s\) · 0 ignored · 0 error\(s\)/, text);
  assert.match(text, /rows\/s/);
  const shown = Object.fromEntries((await page.$$eval('#import-summary .summary-rows tbody tr', (trs) => trs.map((tr) => [...tr.children].map((td) => td.textContent)))).map(([k, v]) => [k, Number(v.replaceAll(',', ''))]));
  assert.ok(shown.amc_data > 5_000 && shown.amc_file === 1, JSON.stringify(shown));
  const afterRows = await tableRows();
  for (const [table, n] of Object.entries(shown)) assert.equal(afterRows[table] - before[table], n, `${table}: table count grew by the summary's rows`);
  assert.equal(afterRows.motion, before.motion + 1);
  const listed = await page.$$eval('.tables li', (lis) => Object.fromEntries(lis.map((li) => [li.querySelector('code').textContent, Number(li.querySelector('.count').textContent.replaceAll(',', ''))])));
  assert.equal(listed.amc_data, afterRows.amc_data, 'the table list was refreshed');
  assert.match(await page.textContent('#db-note'), /Local changes kept in this browser/);
  // The same files again: duplicates, nothing added.
  await drop({ '02.asf': readFileSync(join(DATA, 'cmu_asf_amc/02/02.asf')), '02_01.amc': readFileSync(join(DATA, 'cmu_asf_amc/02/02_01.amc')) });
  assert.match(await page.textContent('#import-summary .summary-counts'), /^0 file\(s\) imported · 2 duplicate\(s\)/);
  assert.equal((await tableRows()).amc_data, afterRows.amc_data);
});

test('a bad file shows an error naming the file, and the rest still imports', async () => {
  const { page } = site;
  // A C3D header (parameter block 2, key 0x50) cut off inside the parameter section.
  let bad;
  const real = join(DATA, 'c3d_org_samples/sample_01/Eb015si.c3d');
  if (existsSync(real)) bad = readFileSync(real).subarray(0, 700);
  else {
    bad = Buffer.alloc(700);
    bad[0] = 2;
    bad[1] = 0x50;
    bad[512 + 2] = 8;
    bad[512 + 3] = 0x54;
  }
  await drop({ 'bad.c3d': bad });
  const errors = await page.$$eval('#import-summary .import-errors li', (lis) => lis.map((li) => li.textContent));
  assert.equal(errors.length, 1, errors.join(' | '));
  assert.match(errors[0], /^bad\.c3d: \S/);
  assert.doesNotMatch(errors[0], /^bad\.c3d: bad\.c3d/, 'the path once');
  assert.match(await page.textContent('#import-summary .summary'), /1 error\(s\)/);
  await page.evaluate(() => window.scrollTo(0, 0));
  if (HAVE_DATA) {
    // The screenshot: a real import and a bad file, with the table list.
    const text = await drop({ 'cmu/02/02.asf': readFileSync(join(DATA, 'cmu_asf_amc/02/02.asf')), 'cmu/02/02_01_crlf.amc': readFileSync(join(DATA, 'cmu_asf_amc/02/02_01_crlf.amc')), 'broken/bad.c3d': bad });
    assert.match(text, /1 file\(s\) imported · 1 duplicate\(s\) · 0 ignored · 1 error\(s\)/, text);
    await shot('screenshot-import.png');
  }
});

test('the service worker precaches database images up to 20 MB, demo.sqlite among them', (t) => {
  const dist = join(ROOT, 'web/dist');
  if (!existsSync(join(dist, 'db/index.json'))) {
    if (process.env.CI) assert.fail('CI: the build has no web/dist/db/ (the build writes demo.sqlite and index.json)');
    t.skip('this build has no db/ images (web/public/db/ is written by the build)');
    return;
  }
  const sw = readFileSync(join(dist, 'sw.js'), 'utf8');
  const assets = JSON.parse(/const ASSETS = (\[[\s\S]*?\]);/.exec(sw)[1]);
  assert.ok(assets.includes('./db/index.json'));
  assert.ok(assets.includes('./db/demo.sqlite'), 'the field PWA has the demo database offline');
  for (const f of readdirSync(join(dist, 'db')).filter((n) => n.endsWith('.sqlite'))) {
    const size = statSync(join(dist, 'db', f)).size;
    assert.equal(assets.includes(`./db/${f}`), size <= 20 * 1024 * 1024, `${f}: ${size} bytes`);
  }
});

test('no console errors along the way', () => {
  assert.deepEqual(site.errors, []);
});
