// `npm run bench` (wasm part): the cases of cases.mjs in Node and in headless Chromium.
import { performance } from 'node:perf_hooks';
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { ROOT, openSite } from '../e2e/harness.mjs';
import { runAll, format } from './cases.mjs';

const fewimu = await import(join(ROOT, 'pkg/node.js'));
const nodeRows = runAll(fewimu, () => performance.now());
console.log(format(nodeRows, `wasm in Node ${process.version} (median of 15 runs)`));

writeFileSync(
  join(ROOT, 'wasm-tests/bench/index.html'),
  `<!doctype html><link rel="icon" href="data:,"><title>fewimu wasm benchmark</title><pre id="out">running…</pre>
<script type="module">
import init, * as fewimu from '../../pkg/fewimu.js';
import { runAll, format } from './cases.mjs';
await init();
window.rows = runAll(fewimu, () => performance.now());
document.getElementById('out').textContent = format(window.rows, 'wasm in this browser');
</script>`,
);
const site = await openSite({ dir: ROOT, requireIndex: false });
try {
  await site.page.goto(`${site.url}wasm-tests/bench/index.html`);
  await site.page.waitForFunction(() => window.rows, null, { timeout: 300_000 });
  const version = await site.browser.version();
  console.log(format(await site.page.evaluate(() => window.rows), `wasm in headless Chromium ${version} (median of 15 runs)`));
} finally {
  await site.close();
}
console.log('\n  (the page is wasm-tests/bench/index.html: serve the repository root and open it in any browser)');
