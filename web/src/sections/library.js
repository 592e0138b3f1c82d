// Library section: the in-browser motion database (sql.js in the worker). Shows the
// tables and an SQL console; opens and saves SQLite images. The database issue adds
// import and search.
import { h } from './dom.js';

const EXAMPLE = `-- Keywords under 'locomotion', at any depth (the hierarchy is parent_id).
WITH RECURSIVE below(id, keyword, depth) AS (
  SELECT id, keyword, 0 FROM keywords WHERE keyword = 'locomotion'
  UNION ALL
  SELECT k.id, k.keyword, b.depth + 1 FROM keywords k JOIN below b ON k.parent_id = b.id
)
SELECT keyword, depth FROM below ORDER BY depth, keyword;`;

export function mountLibrary(root, bridge, info) {
  const tableList = h('ul', { class: 'tables', 'aria-label': 'tables' });
  const editor = h('textarea', { class: 'sql', spellcheck: 'false', 'aria-label': 'SQL query', rows: 9 });
  editor.value = EXAMPLE;
  const runBtn = h('button', { type: 'button', class: 'primary', title: 'Ctrl+Enter' }, 'Run');
  const saveBtn = h('button', { type: 'button' }, 'Save database…');
  const openInput = h('input', { type: 'file', accept: '.sqlite,.sqlite3,.db,application/vnd.sqlite3', hidden: true });
  const openBtn = h('button', { type: 'button', onclick: () => openInput.click() }, 'Open database…');
  const results = h('div', { class: 'results', 'aria-live': 'polite' });

  root.append(
    h('div', { class: 'library' },
      h('aside', {}, h('h2', {}, 'Database'), h('div', { class: 'row' }, openBtn, saveBtn), openInput, h('h2', {}, 'Tables'), tableList),
      h('div', { class: 'console' }, h('h2', {}, 'SQL'), editor, h('div', { class: 'row' }, runBtn, h('span', { class: 'hint' }, 'Ctrl+Enter runs the query · SQLite ', info.sqliteVersion)), results),
    ),
  );

  const showTables = (tables) => {
    tableList.replaceChildren(...tables.map((t) => h('li', {}, h('code', {}, t.name), h('span', { class: 'count' }, String(t.rows)))));
  };
  showTables(info.tables);

  let running = null;
  const run = async () => {
    running?.abort();
    running = new AbortController();
    results.replaceChildren(h('p', { class: 'hint' }, 'running…'));
    const t0 = performance.now();
    try {
      const out = await bridge.call('sql', { sql: editor.value }, { signal: running.signal });
      const ms = performance.now() - t0;
      results.replaceChildren(...out.statements.map(renderStatement), h('p', { class: 'hint' }, `${out.statements.length} statement(s), ${out.changes} row(s) changed, ${ms.toFixed(1)} ms`));
      if (out.changes) showTables(await bridge.call('tables'));
    } catch (err) {
      if (err.name === 'AbortError') return;
      results.replaceChildren(h('p', { class: 'error', role: 'alert' }, err.message));
    }
  };
  runBtn.addEventListener('click', run);
  editor.addEventListener('keydown', (e) => {
    if (e.key === 'Enter' && (e.ctrlKey || e.metaKey)) {
      e.preventDefault();
      run();
    }
  });

  saveBtn.addEventListener('click', async () => {
    const bytes = await bridge.call('exportDb');
    const url = URL.createObjectURL(new Blob([bytes], { type: 'application/vnd.sqlite3' }));
    h('a', { href: url, download: 'fewimu.sqlite' }).click();
    setTimeout(() => URL.revokeObjectURL(url), 10_000);
  });
  openInput.addEventListener('change', async () => {
    const file = openInput.files?.[0];
    if (!file) return;
    try {
      const bytes = await file.arrayBuffer();
      showTables(await bridge.call('openDb', { bytes, name: file.name }, { transfer: [bytes] }));
      results.replaceChildren(h('p', { class: 'hint' }, `opened ${file.name}`));
    } catch (err) {
      results.replaceChildren(h('p', { class: 'error', role: 'alert' }, err.message));
    }
    openInput.value = '';
  });
  return { run, editor, results };
}

function renderStatement(st) {
  if (!st.columns.length) return h('p', { class: 'hint' }, `line ${st.line}: done`);
  const head = h('tr', {}, ...st.columns.map((c) => h('th', {}, c)));
  const body = st.rows.map((r) => h('tr', {}, ...r.map((v) => h('td', {}, v === null ? 'NULL' : v instanceof Uint8Array ? `<${v.length} bytes>` : String(v)))));
  const note = st.truncated ? h('p', { class: 'hint' }, `showing ${st.rows.length} of ${st.rowCount} rows`) : h('p', { class: 'hint' }, `${st.rowCount} row(s)`);
  return h('div', { class: 'result' }, h('table', {}, h('thead', {}, head), h('tbody', {}, ...body)), note);
}
