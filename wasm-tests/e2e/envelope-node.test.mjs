// The plots' min/max envelope (web/src/worker/envelope.js) against a brute-force oracle.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { ROOT } from './harness.mjs';

const { envelope } = await import(join(ROOT, 'web/src/worker/envelope.js'));

function rng(seed) {
  let s = seed >>> 0;
  return () => ((s = (Math.imul(s, 1664525) + 1013904223) >>> 0) / 2 ** 32) * 2 - 1;
}

test('a short recording is every sample, a long one a min/max pair per bucket', () => {
  const r = rng(7);
  const a = Float32Array.from({ length: 1000 }, r);
  const b = Float32Array.from({ length: 1000 }, r);
  const all = envelope([a, b], 100, 1000);
  assert.equal(all.decimated, 1);
  assert.equal(all.curves[0], a, 'the curves as given');
  assert.equal(all.t[999], 9.99);
  const e = envelope([a, b], 100, 64);
  const per = Math.ceil(2000 / 64);
  assert.equal(e.decimated, per);
  assert.ok(e.t.length <= 64 + 2, `${e.t.length} points`);
  for (let k = 0; k < e.t.length / 2; k++) {
    const lo = k * per, hi = Math.min(1000, lo + per);
    for (const [c, src] of [[e.curves[0], a], [e.curves[1], b]]) {
      const slice = Array.from(src.slice(lo, hi));
      assert.equal(c[2 * k], Math.min(...slice));
      assert.equal(c[2 * k + 1], Math.max(...slice));
    }
    assert.equal(e.t[2 * k], lo / 100);
    assert.equal(e.t[2 * k + 1], (hi - 1) / 100);
  }
  // Every peak survives.
  assert.equal(Math.max(...e.curves[0]), Math.max(...a));
  assert.equal(Math.min(...e.curves[1]), Math.min(...b));
});
