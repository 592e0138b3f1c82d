// Reads criterion's results (target/criterion/<group>/<case>/new/estimates.json) and
// prints each case beside the baseline_* case of its group, measured in the same run.
import { readdirSync, readFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';

const root = join(process.argv[2] ?? 'target', 'criterion');
const ms = (ns) => (ns / 1e6).toFixed(3);
if (!existsSync(root)) {
  console.error(`no criterion results in ${root}`);
  process.exit(1);
}
const rows = [];
for (const group of readdirSync(root).filter((g) => g !== 'report').sort()) {
  const cases = [];
  const walk = (dir, name) => {
    const est = join(dir, 'new', 'estimates.json');
    if (existsSync(est)) cases.push({ name, ns: JSON.parse(readFileSync(est, 'utf8')).median.point_estimate });
    else for (const sub of readdirSync(dir).filter((s) => s !== 'report')) walk(join(dir, sub), name ? `${name}/${sub}` : sub);
  };
  walk(join(root, group), '');
  for (const c of cases.filter((c) => !c.name.startsWith('baseline'))) {
    const param = c.name.includes('/') ? c.name.split('/').pop() : null;
    for (const b of cases.filter((b) => b.name.startsWith('baseline') && (param === null || !b.name.includes('/') || b.name.endsWith(`/${param}`)))) {
      rows.push([group, c.name, b.name, ms(b.ns), ms(c.ns), (c.ns / b.ns).toFixed(3)]);
    }
  }
}
const head = ['group', 'case', 'baseline', 'base ms', 'case ms', 'case/base'];
const widths = head.map((h, i) => Math.max(h.length, ...rows.map((r) => r[i].length)));
console.log('\nnative (criterion medians)');
for (const r of [head, ...rows]) console.log('  ' + r.map((v, i) => (i >= 3 ? v.padStart(widths[i]) : v.padEnd(widths[i]))).join('  '));
