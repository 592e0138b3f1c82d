// The same Rust, two targets: the native `fewimu` CLI and the wasm module in the page must
// give the same pre-processed signal for a real recording (the OpenSense example: Xsens
// MT Manager export of the back sensor, 100 Hz, no packet gaps).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { openSite, appReady, ROOT } from './harness.mjs';

const DATA = resolve(process.env.FEWIMU_DATA ?? join(ROOT, '../shared/data'));
const FILE = join(DATA, 'xsens_mt_opensense_example/MT_012005D6_009-001_00B42268.txt');

test('native CLI and wasm in Chromium agree on a real trunk-sensor recording', async (t) => {
  if (!existsSync(FILE)) {
    if (process.env.CI) assert.fail(`CI: the shared data is missing (${FILE})`);
    t.skip(`no shared data at ${DATA} (set FEWIMU_DATA)`);
    return;
  }
  const native = JSON.parse(
    execFileSync('cargo', ['run', '--quiet', '-p', 'fewimu-cli', '--', 'preprocess', FILE, '--format', 'json'], { cwd: ROOT, encoding: 'utf8', maxBuffer: 64 << 20 }),
  );
  // An independent reader of the same table, in JavaScript.
  const lines = readFileSync(FILE, 'utf8').split(/\r?\n/);
  const header = lines.findIndex((l) => l.startsWith('PacketCounter'));
  assert.ok(header > 0, 'the Xsens header line');
  const cols = lines[header].split('\t');
  const idx = ['Acc_X', 'Acc_Y', 'Acc_Z'].map((c) => cols.indexOf(c));
  const rows = lines.slice(header + 1).filter((l) => l.trim());
  const acc = new Float32Array(rows.length * 3);
  rows.forEach((l, i) => {
    const f = l.split('\t');
    idx.forEach((c, k) => (acc[3 * i + k] = Number(f[c])));
  });
  assert.equal(rows.length, native.frames_in);
  assert.equal(native.filled_samples, 0);
  assert.equal(native.rate_in_hz, 100);

  const site = await openSite();
  try {
    await site.page.goto(site.url);
    assert.equal(await appReady(site.page), 'true');
    const wasm = await site.page.evaluate(
      (data) => window.fewimu.bridge.call('preprocessAcc', { acc: new Float32Array(data), rateInHz: 100 }).then((r) => Array.from(r)),
      Array.from(acc),
    );
    assert.equal(wasm.length, native.frames_out);
    // The CLI writes each f32 exactly (shortest round-trip form), so the two builds of
    // the same Rust must agree bit for bit.
    const differing = wasm.findIndex((v, k) => v !== native.dyn_acc_mps2[k]);
    assert.equal(differing, -1, `sample ${differing}: wasm ${wasm[differing]} vs native ${native.dyn_acc_mps2[differing]}`);
  } finally {
    await site.close();
  }
});
