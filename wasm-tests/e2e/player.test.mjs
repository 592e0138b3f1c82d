// End-to-end tests of the motion player on the built site with the database image built
// from the shared data (web/dist/db/real.sqlite): search by actor and event (with the
// keyword hierarchy), load, play, the skeleton moves (pixels of the viewer region differ
// between frames), the annotation track, transport and keyboard, several motions at
// once with their frame times, markers with labels, IMU glyphs, a quadruped, a console
// query sent to the player, PNG and BVH export, and bad input. Every expected count is
// read here with sql.js from the image itself, not through the app.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import initSqlJs from 'sql.js';
import { openSite, appReady, ROOT, ARTIFACTS } from './harness.mjs';

const DIST = join(ROOT, 'web/dist');
const REAL = join(DIST, 'db/real.sqlite');
const DATA = resolve(process.env.FEWIMU_DATA ?? join(ROOT, '../shared/data'));
const HAVE = existsSync(REAL);
if (!HAVE && process.env.CI) throw new Error(`CI: ${REAL} is missing (the build makes it from the shared data at ${DATA})`);
const skip = !HAVE && `no ${REAL}: build with the shared data (FEWIMU_DATA) to run the player tests`;

let site;
let real;

/** Motions of `actor` annotated with `keyword` or a keyword below it, walked in JS. */
function expectedMotions(db, { actor, keyword }) {
  const kw = db.exec('SELECT id, keyword, parent_id FROM keywords')[0].values;
  const ids = new Set(kw.filter((k) => k[1] === keyword).map((k) => k[0]));
  for (let grew = true; grew; ) {
    grew = false;
    for (const [id, , parent] of kw) if (ids.has(parent) && !ids.has(id)) ids.add(id), (grew = true);
  }
  const annotated = new Set(db.exec('SELECT motion_id, keyword_id FROM annotations')[0].values.filter(([, k]) => ids.has(k)).map(([m]) => m));
  const byActor = actor
    ? new Set(db.exec('SELECT am.motion_id FROM actors_motion am JOIN actors a ON a.id = am.actors_id WHERE a.name = ?', [actor])[0]?.values.map((r) => r[0]) ?? [])
    : null;
  const names = Object.fromEntries(db.exec('SELECT id, name FROM motion')[0].values);
  return [...annotated].filter((m) => !byActor || byActor.has(m)).map((m) => names[m]).sort();
}

async function openReal(page) {
  await page.goto(site.url + '#library');
  await appReady(page);
  if ((await page.inputValue('#db-select')) !== 'real.sqlite') {
    await page.selectOption('#db-select', 'real.sqlite');
    await page.waitForFunction(() => /real\.sqlite/.test(document.querySelector('#db-info')?.textContent ?? ''), null, { timeout: 120_000 });
  }
  await page.click('a[data-section="viewer"]');
  await page.waitForFunction(() => document.querySelector('#ps-events option'));
}

async function search(page, { actor = '', event = '', source = '', number = '' }) {
  await page.fill('#ps-actor', actor);
  await page.fill('#ps-event', event);
  await page.selectOption('#ps-source', source);
  await page.fill('#ps-number', String(number));
  await page.evaluate(() => (document.querySelector('#ps-info').textContent = ''));
  await page.click('#player-search button[type="submit"]');
  await page.waitForFunction(() => !['', 'searching…'].includes(document.querySelector('#ps-info').textContent));
  return page.$$eval('#ps-results li .ps-name', (els) => els.map((e) => e.textContent));
}

async function loadChecked(page, n) {
  await page.click('#ps-load');
  await page.waitForFunction((k) => document.querySelector('#viewer').dataset.loaded === String(k) && !document.querySelector('#viewer').dataset.loading, n, { timeout: 60_000 });
}

/** Pixels that differ between two renders of the viewer region, counted in the page. */
async function framePixels(page, timeS) {
  return page.evaluate((t) => {
    const v = window.fewimu.sections.viewer;
    v.seek(t);
    const { pixels, width, height, boneLike } = v.pixelStats({ keep: true });
    const prev = window.__prevPixels;
    let differ = 0;
    if (prev && prev.length === pixels.length) {
      for (let i = 0; i < pixels.length; i += 4) if (Math.abs(pixels[i] - prev[i]) + Math.abs(pixels[i + 1] - prev[i + 1]) + Math.abs(pixels[i + 2] - prev[i + 2]) > 30) differ++;
    }
    window.__prevPixels = pixels;
    return { differ, width, height, boneLike, frame: v.frame };
  }, timeS);
}

before(async () => {
  if (!HAVE) return;
  const SQL = await initSqlJs();
  real = new SQL.Database(readFileSync(REAL));
  site = await openSite({ viewport: { width: 1280, height: 800 } });
});

after(async () => {
  real?.close();
  await site?.close();
});

test('search by actor bd and event throwBasketball, load, play: the skeleton moves and the annotation track shows the segment', { skip }, async () => {
  const { page } = site;
  await openReal(page);
  const found = await search(page, { actor: 'bd', event: 'throwBasketball' });
  const expected = expectedMotions(real, { actor: 'bd', keyword: 'throwBasketball' });
  assert.ok(expected.length >= 1, 'the image holds bd throwBasketball');
  assert.deepEqual(found, expected);
  assert.match(await page.textContent('#ps-info'), new RegExp(`^${expected.length} motion`));
  await loadChecked(page, 1);
  const legend = await page.textContent('#pl-legend');
  assert.match(legend, /HDM_bd_throwBasketball_001_120/);
  // The ASF's 31 joints (root + 30 bones), and an end site at the tip of each leaf bone.
  const bonesOf = real.exec("SELECT j.name, p.name FROM skeleton s JOIN joints j ON j.id = s.joint_id LEFT JOIN joints p ON p.id = s.parent_id JOIN amc_file f ON f.skeleton_id = s.skeleton_id JOIN motion m ON m.id = f.motion_id WHERE m.name = 'HDM_bd_throwBasketball_001_120'")[0].values;
  assert.equal(bonesOf.length, 31);
  const leaves = bonesOf.filter(([n]) => !bonesOf.some(([, p]) => p === n)).length;
  assert.match(legend, new RegExp(`${31 + leaves} joints`));
  const names = await page.evaluate(() => window.fewimu.sections.viewer.motion.names);
  assert.equal(names.length, 31 + leaves);
  for (const [n] of bonesOf) assert.ok(names.includes(n), n);
  const [frames] = real.exec("SELECT frame_count FROM amc_file f JOIN motion m ON m.id = f.motion_id WHERE m.name = 'HDM_bd_throwBasketball_001_120'")[0].values[0];
  assert.match(await page.textContent('#pl-readout'), new RegExp(`frame \\d+/${frames} `));

  // The annotation track: the class segment spans the take.
  const segments = await page.$$eval('#pl-track .segment', (els) => els.map((e) => ({ keyword: e.dataset.keyword, start: Number(e.dataset.start), end: Number(e.dataset.end), text: e.textContent, width: e.getBoundingClientRect().width })));
  const seg = segments.find((s) => s.keyword === 'throwBasketball');
  assert.ok(seg, JSON.stringify(segments));
  const [[start, end]] = real.exec("SELECT startframe, endframe FROM annotations a JOIN keywords k ON k.id = a.keyword_id JOIN motion m ON m.id = a.motion_id WHERE m.name = 'HDM_bd_throwBasketball_001_120' AND k.keyword = 'throwBasketball'")[0].values;
  assert.deepEqual([seg.start, seg.end, seg.text], [start, end, 'throwBasketball']);
  assert.ok(seg.width > 300, `the segment spans the track: ${seg.width}px`);

  // Playing advances the clock.
  const t0 = await page.evaluate(() => window.fewimu.sections.viewer.timeS);
  await page.waitForTimeout(500);
  const t1 = await page.evaluate(() => window.fewimu.sections.viewer.timeS);
  assert.notEqual(t0, t1, 'playback advances');

  // Paused, fixed camera: three frames, the figure moves between them.
  await page.click('#pl-play');
  await page.uncheck('#follow-root');
  await page.click('#pl-reset');
  await page.evaluate(() => (window.__prevPixels = null));
  const shots = [];
  for (const [i, f] of [[0, 0], [1, Math.round(frames * 0.45)], [2, frames - 1]]) {
    const p = await framePixels(page, f / 120);
    assert.equal(p.frame, f);
    assert.ok(p.boneLike > 800, `frame ${f}: bone pixels ${p.boneLike}`);
    if (i > 0) assert.ok(p.differ > 400, `frame ${f}: only ${p.differ} pixels changed since the last shot`);
    shots.push(await site.screenshot(`player-bd-throwBasketball-frame-${f}`));
  }
  // Clicking the segment jumps to its start.
  await page.evaluate(() => window.fewimu.sections.viewer.seek(1.5));
  await page.click('#pl-track .segment[data-keyword="throwBasketball"]', { position: { x: 4, y: 5 } });
  assert.ok(Math.abs(await page.evaluate(() => window.fewimu.sections.viewer.timeS) - start / 120) < 1e-6);
});

test('an event finds the motions of every keyword below it', { skip }, async () => {
  const { page } = site;
  const found = await search(page, { event: 'sports' });
  const expected = expectedMotions(real, { keyword: 'sports' });
  assert.deepEqual(found, expected);
  const children = real.exec("SELECT k.keyword FROM keywords k JOIN keywords p ON p.id = k.parent_id WHERE p.keyword = 'sports'")[0]?.values.map((r) => r[0]) ?? [];
  assert.ok(children.length >= 2, `sports has children: ${children}`);
  assert.ok(found.some((n) => /throwBasketball/.test(n)) && found.length > expectedMotions(real, { keyword: 'throwBasketball' }).length, found.join(', '));
  // The keyword list offers the hierarchy.
  const option = await page.$eval('#ps-events option[value="throwBasketball"]', (o) => o.textContent);
  assert.match(option, /throwBasketball ← throw/);
});

test('transport: step, scrub, speed, loop, keyboard', { skip }, async () => {
  const { page } = site;
  const v = () => page.evaluate(() => ({ t: window.fewimu.sections.viewer.timeS, f: window.fewimu.sections.viewer.frame, playing: window.fewimu.sections.viewer.playing, speed: window.fewimu.sections.viewer.speed }));
  if (await page.textContent('#pl-play') === 'Pause') await page.click('#pl-play');
  await page.evaluate(() => window.fewimu.sections.viewer.seek(0.5));
  await page.click('#pl-next');
  assert.equal((await v()).f, 61);
  await page.click('#pl-prev');
  await page.click('#pl-prev');
  assert.equal((await v()).f, 59);
  assert.equal((await v()).playing, false);
  await page.evaluate(() => document.activeElement?.blur());
  await page.keyboard.press('ArrowRight');
  assert.equal((await v()).f, 60);
  await page.keyboard.press('Shift+ArrowRight');
  assert.equal((await v()).f, 70);
  await page.keyboard.press('Space');
  assert.equal((await v()).playing, true);
  await page.keyboard.press('Space');
  assert.equal((await v()).playing, false);
  await page.selectOption('#pl-speed', '0.25');
  assert.equal((await v()).speed, 0.25);
  // Scrubbing moves the clock.
  await page.$eval('#pl-scrub', (el) => {
    el.value = String(Number(el.max) / 2);
    el.dispatchEvent(new Event('input'));
  });
  const max = Number(await page.getAttribute('#pl-scrub', 'max'));
  assert.ok(Math.abs((await v()).t - max / 2) < 1e-6);
  // Without loop, playback stops at the end.
  await page.uncheck('#pl-loop');
  await page.selectOption('#pl-speed', '4');
  await page.evaluate(() => window.fewimu.sections.viewer.seek(window.fewimu.sections.viewer.endS - 0.2));
  await page.click('#pl-play');
  await page.waitForFunction(() => !window.fewimu.sections.viewer.playing, null, { timeout: 5000 });
  assert.equal(await page.textContent('#pl-play'), 'Play');
  await page.check('#pl-loop');
  await page.selectOption('#pl-speed', '1');
});

test('three 120 Hz motions of 31 joints play together: frame times, side by side, comparison palette', { skip }, async () => {
  const { page } = site;
  const found = await search(page, { event: 'throwBasketball', source: 'HDM05' });
  const expected = expectedMotions(real, { keyword: 'throwBasketball' }).filter((n) => n.startsWith('HDM_'));
  assert.deepEqual(found, expected);
  assert.ok(found.length >= 3, found.join(', '));
  await page.check('#ps-all');
  await loadChecked(page, found.length);
  // 31 ASF joints each (the end sites of the leaf bones come on top).
  const joints = await page.evaluate(() => window.fewimu.sections.viewer.entries.map((e) => [e.skeleton.names.filter((n) => !n.endsWith('_end')).length, e.skeleton.rateHz]));
  assert.ok(joints.every(([j, r]) => j === 31 && r === 120), JSON.stringify(joints));
  await page.check('#follow-root');
  await page.selectOption('#pl-layout', 'side');
  await page.selectOption('#pl-palette', 'comparison');
  const colours = await page.$$eval('#pl-legend .swatch', (els) => els.map((e) => getComputedStyle(e).backgroundColor));
  assert.deepEqual(colours.slice(0, 3), ['rgb(224, 69, 58)', 'rgb(58, 123, 224)', 'rgb(58, 166, 85)']);
  const offsets = await page.evaluate(() => window.fewimu.sections.viewer.entries.map((e) => e.offset.x));
  assert.ok(new Set(offsets).size === offsets.length, `side by side: ${offsets}`);
  // Frame times while playing: requestAnimationFrame intervals over 3 s at each quality.
  const measure = (quality) =>
    page.evaluate(async (q) => {
      const v = window.fewimu.sections.viewer;
      v.setQuality(q);
      v.playing = true;
      await new Promise((r) => setTimeout(r, 400));
      const since = v.frameCount;
      await new Promise((r) => setTimeout(r, 3000));
      return { ...v.frameStats(since), quality: v.quality, pixelRatio: v.renderer.getPixelRatio() };
    }, quality);
  const high = await measure('high');
  const low = await measure('low');
  const auto = await measure('auto');
  for (const s of [high, low]) assert.ok(s.frames >= 3, JSON.stringify(s));
  const report = { motions: found.length, asfJoints: 31, rateHz: 120, viewport: [1280, 800], high, low, auto, note: 'headless Chromium (Debian), SwiftShader WebGL on the CPU; requestAnimationFrame intervals in ms' };
  writeFileSync(join(ARTIFACTS, 'player-frame-times.json'), JSON.stringify(report, null, 2));
  for (const [k, s] of Object.entries({ high, low, auto })) console.log(`# player: ${found.length} × 31-joint motions @ 120 Hz, quality ${k}${k === 'auto' ? ` → ${s.quality}` : ''}: rAF p50 ${s.p50.toFixed(1)} ms, p95 ${s.p95.toFixed(1)} ms over ${s.frames} frames`);
  assert.ok(low.p50 <= high.p50, `low quality is not faster: ${low.p50} vs ${high.p50} ms`);
  await page.evaluate(() => window.fewimu.sections.viewer.setQuality('high'));
  await site.screenshot('player-three-throws-side-by-side');
  await page.selectOption('#pl-layout', 'overlay');
  await page.selectOption('#pl-palette', 'distinct');
});

test('an AMC with its C3D: markers with labels on hover, time-aligned with the skeleton', { skip }, async () => {
  const { page } = site;
  const found = await search(page, { actor: 'dg', source: 'HDM05', number: 3 });
  assert.ok(found.includes('HDM_dg_06-03_03_120'), found.join(', '));
  await page.$$eval('#ps-results input', (els) => els.forEach((e) => (e.checked = e.closest('li').textContent.includes('HDM_dg_06-03_03_120'))));
  await page.dispatchEvent('#ps-results', 'change');
  await loadChecked(page, 1);
  const [labels] = real.exec("SELECT count(*) FROM markers k WHERE k.id IN (SELECT DISTINCT marker_id FROM c3d_data d JOIN c3d_file f ON f.id = d.c3d_file_id JOIN motion m ON m.id = f.motion_id WHERE m.name = 'HDM_dg_06-03_03_120')")[0].values[0];
  const info = await page.evaluate(() => {
    const e = window.fewimu.sections.viewer.entries[0];
    return { markers: e.markers.count, joints: e.skeleton.joints, frames: [e.markers.frames, e.skeleton.frames] };
  });
  assert.equal(info.markers, labels);
  assert.deepEqual(info.frames, [202, 202]);
  await page.click('#pl-play');
  // The markers sit on the skeleton: the four pelvis markers surround the root joint in
  // every shown frame (a wrong axis turn puts them metres away).
  const gaps = await page.evaluate(() => {
    const v = window.fewimu.sections.viewer;
    const out = [];
    for (const t of [0, 0.5, 1.0, 1.6]) {
      v.seek(t);
      const e = v.entries[0];
      const s = e.skeleton;
      const m = e.markers;
      const c = [0, 0, 0];
      for (const name of ['LFWT', 'RFWT', 'LBWT', 'RBWT']) {
        const i = m.labels.findIndex((l) => l.endsWith(`:${name}`));
        for (let a = 0; a < 3; a++) c[a] += m.positions[(m.frame * m.count + i) * 3 + a] / 4;
      }
      const r = s.frame * s.joints * s.stride;
      out.push(Math.hypot(c[0] - s.data[r], c[1] - s.data[r + 1], c[2] - s.data[r + 2]));
    }
    return out;
  });
  assert.ok(gaps.every((g) => g < 0.1), `pelvis markers from the root joint: ${gaps.map((g) => g.toFixed(3))} m`);
  // Hover over a marker: its label shows.
  await page.uncheck('#follow-root');
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const point = await page.evaluate(() => {
    const v = window.fewimu.sections.viewer;
    const m = v.entries[0].markers;
    const xyz = m.mesh.geometry.attributes.position.array;
    for (let i = 0; i < m.count; i++) {
      const k = (m.frame * m.count + i) * 3;
      if (!Number.isFinite(m.positions[k])) continue;
      const p = v.camera.position.clone().set(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]).project(v.camera);
      const r = v.canvas.getBoundingClientRect();
      return { x: r.left + ((p.x + 1) / 2) * r.width, y: r.top + ((1 - p.y) / 2) * r.height, label: m.labels[i] };
    }
    return null;
  });
  assert.ok(point);
  await page.mouse.move(point.x - 1, point.y);
  await page.mouse.move(point.x, point.y);
  await page.waitForSelector('.stage .tooltip:not([hidden])', { timeout: 10_000 });
  const tip = await page.textContent('.stage .tooltip');
  const markerLabels = await page.evaluate(() => window.fewimu.sections.viewer.entries[0].markers.labels);
  assert.ok(markerLabels.includes(tip), `the tooltip '${tip}' is a marker label`);
  await page.check('#follow-root');
  await site.screenshot('player-amc-with-c3d-markers');
  await page.mouse.move(5, 5);
});

test('a marker-only C3D plays, and its events sit on the annotation track', { skip }, async () => {
  const { page } = site;
  const [[motionId, name, rate, events]] = real.exec("SELECT m.id, m.name, f.frame_rate, count(e.id) FROM motion m JOIN c3d_file f ON f.motion_id = m.id JOIN c3d_event e ON e.c3d_file_id = f.id WHERE e.frame IS NOT NULL GROUP BY m.id ORDER BY count(e.id) DESC LIMIT 1")[0].values;
  const ev = real.exec('SELECT e.frame, e.label, e.context FROM c3d_event e JOIN c3d_file f ON f.id = e.c3d_file_id WHERE f.motion_id = ? ORDER BY e.time_s', [motionId])[0].values;
  await page.evaluate((id) => window.fewimu.sections.viewer.player.loadIds([id]), motionId);
  await page.waitForFunction(() => document.querySelector('#viewer').dataset.loaded === '1' && !document.querySelector('#viewer').dataset.loading);
  assert.match(await page.textContent('#pl-legend'), new RegExp(name.replace(/[.*+?^${}()|[\]\\]/g, '\\$&')));
  const ticks = await page.$$eval('#pl-track .event', (els) => els.map((e) => ({ label: e.dataset.label, s: Number(e.dataset.startS) })));
  assert.equal(ticks.length, events);
  ticks.forEach((t, i) => assert.ok(Math.abs(t.s - ev[i][0] / rate) < 1e-9, `event ${i}: ${t.s} s vs frame ${ev[i][0]}`));
  await page.evaluate(() => (window.fewimu.sections.viewer.playing = false));
  await page.click('#pl-track .event >> nth=1', { force: true });
  const t = await page.evaluate(() => window.fewimu.sections.viewer.timeS);
  assert.ok(Math.abs(t - ev[1][0] / rate) < 1e-9, `jumped to ${t}`);
  // The markers move between the first and the last event.
  await page.uncheck('#follow-root');
  await page.evaluate(() => (window.__prevPixels = null));
  await framePixels(page, ev[0][0] / rate);
  const moved = await framePixels(page, ev[ev.length - 1][0] / rate);
  assert.ok(moved.differ > 30, `markers moved: ${JSON.stringify(moved)}`);
  await page.check('#follow-root');
  await page.evaluate((t) => window.fewimu.sections.viewer.seek(t), ev[Math.floor(ev.length / 2)][0] / rate);
  await page.click('#pl-reset');
  await site.screenshot('player-c3d-events');
});

test('takes of different rates share one clock: a 60 Hz dog clip beside a 120 Hz HDM05 take', { skip }, async () => {
  const { page } = site;
  await search(page, { actor: 'bd', event: 'throwBasketball' });
  await loadChecked(page, 1);
  // Add a 60 Hz take (a dog clip) with Add, which keeps what plays.
  const [[dog]] = real.exec("SELECT m.name FROM motion m JOIN bvh_file f ON f.motion_id = m.id WHERE f.frame_rate < 61 AND f.frame_rate > 59 ORDER BY m.name LIMIT 1")[0].values;
  await search(page, { actor: dog.split('_')[0] });
  await page.$$eval('#ps-results input', (els, n) => els.forEach((e) => (e.checked = e.closest('li').querySelector('.ps-name').textContent === n)), dog);
  await page.dispatchEvent('#ps-results', 'change');
  await page.click('#ps-add');
  await page.waitForFunction(() => document.querySelector('#viewer').dataset.loaded === '2' && !document.querySelector('#viewer').dataset.loading, null, { timeout: 60_000 });
  const frames = await page.evaluate(() => {
    const v = window.fewimu.sections.viewer;
    v.playing = false;
    return [0.5, 1, 2].map((t) => {
      v.seek(t);
      return v.entries.map((e) => [e.skeleton.rateHz, e.skeleton.frame]);
    });
  });
  for (const [i, t] of [0.5, 1, 2].entries()) {
    const [[r0, f0], [r1, f1]] = frames[i];
    assert.equal(f0, Math.round(t * r0), `t = ${t}: ${JSON.stringify(frames[i])}`);
    assert.ok(Math.abs(f1 - t * r1) <= 1, `t = ${t}: ${JSON.stringify(frames[i])}`);
  }
  assert.equal(await page.$$eval('#pl-legend .legend-item', (els) => els.length), 2);
  // Removing one from the legend leaves the other.
  await page.click('#pl-legend .legend-item:last-child button.remove');
  await page.waitForFunction(() => document.querySelector('#viewer').dataset.loaded === '1');
});

test('a quadruped (dog BVH) plays with the same controls', { skip }, async () => {
  const { page } = site;
  const [[name, animal]] = real.exec("SELECT m.name, a.name FROM motion m JOIN animal_motion x ON x.motion_id = m.id JOIN animal a ON a.id = x.animal_id JOIN bvh_file f ON f.motion_id = m.id ORDER BY m.name LIMIT 1")[0].values;
  const found = await search(page, { actor: animal });
  assert.ok(found.includes(name), `${name} in ${found.join(', ')}`);
  await page.$$eval('#ps-results input', (els, n) => els.forEach((e) => (e.checked = e.closest('li').querySelector('.ps-name').textContent === n)), name);
  await page.dispatchEvent('#ps-results', 'change');
  await loadChecked(page, 1);
  const [[joints]] = real.exec('SELECT count(*) FROM skeleton s JOIN bvh_file f ON f.skeleton_id = s.skeleton_id JOIN motion m ON m.id = f.motion_id WHERE m.name = ?', [name])[0].values;
  assert.equal(await page.evaluate(() => window.fewimu.sections.viewer.motion.joints), joints);
  await page.click('#pl-reset');
  const stats = await page.evaluate(() => window.fewimu.sections.viewer.pixelStats());
  assert.ok(stats.boneLike > 300, JSON.stringify(stats));
  await site.screenshot('player-dog');
});

test('a query of the console that returns motion ids plays in the viewer', { skip }, async () => {
  const { page } = site;
  await page.click('a[data-section="library"]');
  await page.fill('textarea.sql', "SELECT id AS motion_id, name FROM motion WHERE name LIKE 'HDM_bk%throw%' ORDER BY name");
  await page.click('.query-panel button:has-text("Run")');
  await page.waitForSelector('.results .play-result');
  await page.click('.results .play-result');
  await page.waitForFunction(() => location.hash === '#viewer' && document.querySelector('#viewer').dataset.loaded === '1' && !document.querySelector('#viewer').dataset.loading, null, { timeout: 60_000 });
  assert.match(await page.textContent('#pl-legend'), /HDM_bk_throwBasketball/);
  // A result without motion ids has no button.
  await page.click('a[data-section="library"]');
  await page.fill('textarea.sql', 'SELECT keyword FROM keywords');
  await page.click('.query-panel button:has-text("Run")');
  await page.waitForFunction(() => /rows 1–/.test(document.querySelector('.results .range')?.textContent ?? ''));
  assert.equal(await page.$('.results .play-result'), null);
  await page.click('a[data-section="viewer"]');
});

test('PNG of the view and BVH of the loaded motion', { skip }, async () => {
  const { page } = site;
  const [png] = await Promise.all([page.waitForEvent('download'), page.click('#pl-png')]);
  const bytes = readFileSync(await png.path());
  assert.deepEqual([...bytes.subarray(0, 8)], [137, 80, 78, 71, 13, 10, 26, 10]);
  assert.ok(bytes.length > 20_000, `PNG of ${bytes.length} bytes`);
  const canvas = await page.evaluate(() => [window.fewimu.sections.viewer.canvas.width, window.fewimu.sections.viewer.canvas.height]);
  assert.deepEqual([bytes.readUInt32BE(16), bytes.readUInt32BE(20)], canvas, 'the PNG has the canvas size');
  const [bvh] = await Promise.all([page.waitForEvent('download'), page.click('#pl-legend button.bvh')]);
  assert.match(bvh.suggestedFilename(), /^HDM_bk_throwBasketball.*\.bvh$/);
  const text = readFileSync(await bvh.path(), 'utf8');
  const fewimu = await import(join(ROOT, 'pkg/node.js'));
  const back = fewimu.readBvh(new TextEncoder().encode(text));
  const [[frames]] = real.exec("SELECT f.frame_count FROM amc_file f JOIN motion m ON m.id = f.motion_id WHERE m.name LIKE 'HDM_bk_throwBasketball%'")[0].values;
  assert.equal(back.frames, frames);
  assert.equal(back.jointCount, await page.evaluate(() => window.fewimu.sections.viewer.motion.joints));
  back.free();
});

test('bad input: an unknown event, a bad motion number, a motion with nothing to play', { skip }, async () => {
  const { page } = site;
  await search(page, { event: 'noSuchKeyword' });
  assert.match(await page.textContent('#ps-info'), /no keyword 'noSuchKeyword'/);
  const [[imuOnly]] = real.exec("SELECT id FROM motion m WHERE NOT EXISTS (SELECT 1 FROM amc_file WHERE motion_id = m.id) AND NOT EXISTS (SELECT 1 FROM bvh_file WHERE motion_id = m.id) AND NOT EXISTS (SELECT 1 FROM c3d_file WHERE motion_id = m.id) AND NOT EXISTS (SELECT 1 FROM trc_file WHERE motion_id = m.id) LIMIT 1")[0].values;
  const err = await page.evaluate((id) => window.fewimu.bridge.call('loadMotions', { motionIds: [id] }).then(() => 'loaded', (e) => e.message), imuOnly);
  assert.match(err, new RegExp(`motion ${imuOnly} .* has no skeletal or marker take to play`));
  const err2 = await page.evaluate(() => window.fewimu.bridge.call('loadMotions', { motionIds: [987654] }).then(() => 'loaded', (e) => e.message));
  assert.match(err2, /motion 987654 is not in the database/);
  const err3 = await page.evaluate(() => window.fewimu.bridge.call('searchMotions', { number: 'x' }).then(() => 'ok', (e) => e.message));
  assert.match(err3, /motion number must be a whole number/);
  // The player still works.
  assert.equal(await page.evaluate(() => window.fewimu.sections.viewer.entries.length), 1);
});

test('IMU glyphs sit on the joints the sensors were attached to (demo image)', { skip }, async () => {
  const { page } = site;
  await page.click('a[data-section="library"]');
  await page.selectOption('#db-select', 'demo.sqlite');
  await page.waitForFunction(() => /demo\.sqlite/.test(document.querySelector('#db-info')?.textContent ?? ''), null, { timeout: 60_000 });
  await page.click('a[data-section="viewer"]');
  await page.waitForFunction(() => [...document.querySelectorAll('#ps-source option')].some((o) => o.value === 'fewimu demo'));
  const found = await search(page, { source: 'fewimu demo' });
  assert.ok(found.length > 0);
  await loadChecked(page, 1);
  const glyphs = await page.evaluate(() => window.fewimu.sections.viewer.entries[0].glyphs?.labels);
  assert.ok(glyphs && glyphs.length === 3, JSON.stringify(glyphs));
  assert.ok(glyphs.some((g) => /lwrist|lhand|wrist/i.test(g)), JSON.stringify(glyphs));
  const segments = await page.$$eval('#pl-track .segment', (els) => els.map((e) => e.dataset.keyword));
  assert.ok(segments.includes('left foot contact') && segments.includes('right foot contact'), segments.join(', '));
  await site.screenshot('player-demo-imu-glyphs');
});

test('high-DPI screens get a drawing buffer at the device pixel ratio', { skip }, async () => {
  const context = await site.browser.newContext({ viewport: { width: 900, height: 600 }, deviceScaleFactor: 2 });
  const page = await context.newPage();
  page.on('pageerror', (e) => site.errors.push(`pageerror (dpr 2): ${e.message}`));
  try {
    await page.goto(site.url + '#viewer');
    await appReady(page);
    const size = await page.evaluate(async () => {
      const v = window.fewimu.sections.viewer;
      v.setQuality('high');
      await new Promise((r) => requestAnimationFrame(r));
      const stage = document.querySelector('#viewer .stage');
      return { buffer: [v.canvas.width, v.canvas.height], css: [stage.clientWidth, stage.clientHeight] };
    });
    assert.deepEqual(size.buffer, size.css.map((c) => c * 2), JSON.stringify(size));
  } finally {
    await context.close();
  }
});

test('no console errors along the way', { skip }, () => {
  assert.deepEqual(site.errors, []);
});
