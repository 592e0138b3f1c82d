// Turns wasm-pack's `--target web` output in pkg/ into a package that works in three
// places: a bundler (Vite, webpack 5: `new URL('fewimu_bg.wasm', import.meta.url)`),
// a browser as a plain ES module, and Node (the `node` export condition loads the wasm
// from disk synchronously, so `await init()` there is a no-op).
import { readFileSync, writeFileSync, copyFileSync, statSync } from 'node:fs';
import { gzipSync } from 'node:zlib';

const pkg = new URL('../pkg/', import.meta.url);
const json = JSON.parse(readFileSync(new URL('package.json', pkg), 'utf8'));

writeFileSync(
  new URL('node.js', pkg),
  `// Node entry point: instantiates the module from the file next to this one.
import { readFileSync } from 'node:fs';
import { initSync } from './fewimu.js';

initSync({ module: readFileSync(new URL('./fewimu_bg.wasm', import.meta.url)) });

export * from './fewimu.js';
export { default } from './fewimu.js';
`,
);

json.files = ['fewimu_bg.wasm', 'fewimu_bg.wasm.d.ts', 'fewimu.js', 'fewimu.d.ts', 'node.js', 'README.md'];
json.exports = {
  '.': { types: './fewimu.d.ts', node: './node.js', default: './fewimu.js' },
  './fewimu_bg.wasm': './fewimu_bg.wasm',
  './package.json': './package.json',
};
json.keywords = ['imu', 'motion-capture', 'biomechanics', 'gait', 'webassembly'];
json.sideEffects = ['./node.js'];
writeFileSync(new URL('package.json', pkg), JSON.stringify(json, null, 2) + '\n');
copyFileSync(new URL('../crates/wasm/README.md', import.meta.url), new URL('README.md', pkg));

const wasm = readFileSync(new URL('fewimu_bg.wasm', pkg));
console.log(
  `[fewimu]   pkg/fewimu_bg.wasm: ${(statSync(new URL('fewimu_bg.wasm', pkg)).size / 1024).toFixed(1)} KiB, ` +
    `${(gzipSync(wasm, { level: 9 }).length / 1024).toFixed(1)} KiB gzipped`,
);
