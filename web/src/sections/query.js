// The query console of the Library (dissertation Figs. 2.3–2.4, §2.1.4): saved queries
// with a parameter form, the SQL editor, Run / Explain / Cancel, results paged by the
// worker (it counts every row and sends one page) and EXPLAIN QUERY PLAN as a tree.
// Values are always bound as parameters, never pasted into the SQL text.
import { h } from './ui.js';
import { DatabaseClient } from '../clients/database.js';
import { PlayerClient } from '../clients/player.js';

const EXAMPLE = `-- Keywords under 'locomotion', at any depth (the hierarchy is parent_id).
WITH RECURSIVE below(id, keyword, depth) AS (
  SELECT id, keyword, 0 FROM keywords WHERE keyword = 'locomotion'
  UNION ALL
  SELECT k.id, k.keyword, b.depth + 1 FROM keywords k JOIN below b ON k.parent_id = b.id
)
SELECT keyword, depth FROM below ORDER BY depth, keyword;`;

const PAGE_SIZE = 100;

export function mountQuery({ bridge, info, onChanged }) {
  const database = new DatabaseClient(bridge);
  const player = new PlayerClient(bridge);
  const saved = info.savedQueries ?? [];
  const picker = h('select', { id: 'query-saved', 'aria-label': 'saved query' },
    h('option', { value: '' }, saved.length ? '— your own SQL —' : '— no saved queries in this build —'),
    ...[['human', 'Human'], ['quadruped', 'Quadruped'], ['dissertation', 'The dissertation’s queries, as printed']].map(([schema, label]) => {
      const qs = saved.filter((q) => q.schema === schema);
      return qs.length ? h('optgroup', { label }, ...qs.map((q) => h('option', { value: q.name }, q.title))) : null;
    }),
  );
  const description = h('p', { class: 'hint query-description' });
  const form = h('form', { id: 'query-params', class: 'params', hidden: true, onsubmit: (e) => (e.preventDefault(), run()) });
  const editor = h('textarea', { class: 'sql', spellcheck: 'false', 'aria-label': 'SQL query', rows: 9 });
  editor.value = EXAMPLE;
  const runBtn = h('button', { type: 'button', class: 'primary', title: 'Ctrl+Enter' }, 'Run');
  const explainBtn = h('button', { type: 'button', id: 'query-explain', title: 'EXPLAIN QUERY PLAN with the same values' }, 'Explain');
  const cancelBtn = h('button', { type: 'button', id: 'query-cancel', disabled: true, title: 'Stops the running query (restarts the worker; nothing saved is lost)' }, 'Cancel');
  const clock = h('span', { class: 'hint', id: 'query-clock' });
  const plan = h('div', { class: 'plan', 'aria-live': 'polite' });
  const results = h('div', { class: 'results', 'aria-live': 'polite' });
  const panel = h('div', { class: 'query-panel' },
    h('h2', {}, 'Query'),
    h('div', { class: 'row saved-row' }, h('label', { class: 'field' }, h('span', { class: 'hint' }, 'Saved query'), picker), description),
    form,
    editor,
    h('div', { class: 'row' }, runBtn, explainBtn, cancelBtn, clock, h('span', { class: 'hint push' }, 'Ctrl+Enter runs · SQLite ', info.sqliteVersion)),
    plan,
    results,
  );

  /** @type {any} the picked saved query */
  let chosen = null;

  function pick(name) {
    chosen = saved.find((q) => q.name === name) ?? null;
    picker.value = chosen?.name ?? '';
    plan.replaceChildren();
    results.replaceChildren();
    if (!chosen) {
      form.hidden = true;
      description.textContent = '';
      return;
    }
    editor.value = chosen.sql;
    description.textContent = chosen.description;
    form.replaceChildren(
      ...chosen.params.map((p) =>
        h('label', { class: 'field' },
          h('span', { class: 'hint' }, `${p.name} (${p.type})`),
          h('input', { name: p.name, value: p.default, dataset: { type: p.type }, inputmode: p.type === 'text' ? undefined : p.type === 'integer' ? 'numeric' : 'decimal', spellcheck: 'false', autocomplete: 'off' }))),
      h('button', { type: 'submit', hidden: true }, 'bind'),
    );
    form.hidden = chosen.params.length === 0;
  }
  picker.addEventListener('change', () => pick(picker.value));
  // Typing other SQL leaves the saved query (its values still bind while the text uses them).
  editor.addEventListener('input', () => {
    if (!chosen || editor.value === chosen.sql) return;
    if (chosen.params.some((p) => editor.value.includes(`:${p.name}`))) return;
    chosen = null;
    picker.value = '';
    form.hidden = true;
    description.textContent = '';
  });

  /** What the worker runs: the saved query bound by the wasm module while the text is
   * the saved one, else the editor's text with the form's values bound by name. */
  function request() {
    // The dissertation's queries as printed have no parameters: their text is the query.
    if (!chosen || chosen.schema === 'dissertation') return { sql: editor.value };
    const values = Object.fromEntries([...form.querySelectorAll('input[name]')].map((i) => [i.name, i.value]));
    if (editor.value === chosen.sql) return { saved: { name: chosen.name, values } };
    const params = {};
    for (const p of chosen.params) params[`:${p.name}`] = typed(p, values[p.name] ?? p.default);
    return { sql: editor.value, params };
  }

  let running = null;
  let ticker = null;
  function setBusy(label) {
    const on = label !== null;
    runBtn.disabled = on;
    explainBtn.disabled = on;
    cancelBtn.disabled = !on;
    clearInterval(ticker);
    clock.textContent = '';
    if (on) {
      const t0 = performance.now();
      const tick = () => (clock.textContent = `${label} ${((performance.now() - t0) / 1000).toFixed(1)} s`);
      tick();
      ticker = setInterval(tick, 100);
    }
  }

  /** Runs `call(options)` (a database client's call) with Cancel armed; renders into
   * `target` with `render`. */
  async function exec(call, target, render, label) {
    if (running) return;
    running = new AbortController();
    setBusy(label);
    target.replaceChildren(h('p', { class: 'hint' }, `${label}…`));
    try {
      const out = await call({ signal: running.signal, terminateOnAbort: true });
      target.replaceChildren(...render(out));
      return out;
    } catch (err) {
      if (err.name !== 'AbortError') {
        target.replaceChildren(h('p', { class: 'error', role: 'alert' }, err.message));
        return null;
      }
      target.replaceChildren(h('p', { class: 'cancelled', role: 'status' }, 'cancelled — reopening the database…'));
      const next = await bridge.restarted;
      if (next) onChanged({ tables: next.tables, database: next.database });
      target.replaceChildren(h('p', { class: 'cancelled', role: 'status' },
        next ? `cancelled · the worker was restarted and ${next.database.title} reopened${next.database.modified ? ' from the copy kept in this browser' : ''}: nothing saved was lost` : 'cancelled · the database could not be reopened (see the status line)'));
      return null;
    } finally {
      running = null;
      setBusy(null);
    }
  }

  async function run() {
    let payload;
    try {
      payload = { ...request(), pageSize: PAGE_SIZE };
    } catch (err) {
      results.replaceChildren(h('p', { class: 'error', role: 'alert' }, err.message));
      return;
    }
    const out = await exec((options) => database.query(payload, options), results, renderRun, 'running');
    if (out?.changed) onChanged(out);
  }

  async function explain() {
    let payload;
    try {
      payload = request();
    } catch (err) {
      plan.replaceChildren(h('p', { class: 'error', role: 'alert' }, err.message));
      return;
    }
    await exec((options) => database.explain(payload, options), plan, renderPlans, 'explaining');
  }

  function renderRun(out) {
    const one = out.statements.length === 1;
    // The values bound to the first statement go with it (for "Play in viewer").
    const parts = out.statements.map((st, i) => renderStatement({ ...st, ms: one ? out.ms : st.ms, params: i === 0 ? out.bound?.params : undefined }, !one));
    const changes = out.changes ? `${out.changes.toLocaleString('en')} row(s) changed` : out.schemaChanged ? 'schema changed' : 'nothing changed';
    const saved = out.changed ? (out.database.warning ? ` · ${out.database.warning}` : ` · saved in this browser (${out.database.storage})`) : '';
    parts.push(h('p', { class: 'hint summary-line' }, `${out.statements.length} statement(s) · ${changes}${saved} · ${out.ms.toFixed(1)} ms`, boundNote(out.bound)));
    return parts;
  }

  /** One statement's result: the page, "rows a–b of N", previous/next. */
  function renderStatement(st, several) {
    if (!st.columns.length) return h('p', { class: 'hint' }, `line ${st.line}: done`);
    const box = h('div', { class: 'result' });
    const fill = (page) => {
      const first = page.rowCount ? page.offset + 1 : 0;
      const last = page.offset + page.rows.length;
      const prev = h('button', { type: 'button', class: 'pager', disabled: page.offset === 0 }, '‹ Previous');
      const next = h('button', { type: 'button', class: 'pager', disabled: last >= page.rowCount }, 'Next ›');
      const canPage = page.cursor !== undefined;
      const go = (offset) => async () => {
        for (const b of [prev, next]) b.disabled = true;
        try {
          const more = await database.page({ cursor: page.cursor, offset, pageSize: PAGE_SIZE });
          fill({ ...more, cursor: page.cursor, ms: more.ms });
        } catch (err) {
          box.append(h('p', { class: 'error', role: 'alert' }, err.message));
        }
      };
      prev.addEventListener('click', go(Math.max(0, page.offset - PAGE_SIZE)));
      next.addEventListener('click', go(page.offset + PAGE_SIZE));
      // A result with motion ids can be played: the whole statement runs again in the
      // worker to collect them (not just this page).
      const playable = st.columns.includes('motion_id') || st.columns.includes('id');
      const playBtn = playable && page.rowCount ? h('button', { type: 'button', class: 'pager play-result', title: 'Load the motions of this result into the viewer' }, 'Play in viewer') : null;
      playBtn?.addEventListener('click', async () => {
        playBtn.disabled = true;
        try {
          const { ids, total, limit } = await player.motionIdsOf({ sql: st.sql, params: st.params });
          window.dispatchEvent(new CustomEvent('fewimu:play', { detail: { ids, total, limit } }));
        } catch (err) {
          box.append(h('p', { class: 'error', role: 'alert' }, err.message));
        } finally {
          playBtn.disabled = false;
        }
      });
      const range = page.rowCount ? `rows ${first.toLocaleString('en')}–${last.toLocaleString('en')} of ${page.rowCount.toLocaleString('en')}` : 'no rows';
      const head = h('div', { class: 'result-head' },
        several ? h('span', { class: 'hint' }, `line ${st.line}`) : null,
        h('span', { class: 'range' }, range),
        page.ms !== undefined ? h('span', { class: 'hint' }, `${page.ms.toFixed(1)} ms`) : null,
        canPage ? prev : null,
        canPage ? next : null,
        playBtn,
        !canPage && page.truncated ? h('span', { class: 'hint' }, 'the statement changed the database, so other pages are not fetched (it would run again)') : null,
      );
      box.replaceChildren(head, h('div', { class: 'table-wrap' }, table(st.columns, page.rows)));
    };
    fill(st);
    return box;
  }

  runBtn.addEventListener('click', run);
  explainBtn.addEventListener('click', explain);
  cancelBtn.addEventListener('click', () => running?.abort());
  editor.addEventListener('keydown', (e) => {
    if (e.key === 'Enter' && (e.ctrlKey || e.metaKey)) {
      e.preventDefault();
      run();
    }
  });

  return {
    panel,
    editor,
    results,
    plan,
    run,
    explain,
    pick,
    /** The database was replaced: old results and pages are gone. */
    reset() {
      plan.replaceChildren();
      results.replaceChildren();
    },
  };
}

function typed(p, text) {
  if (p.type === 'integer') {
    if (!/^\s*[-+]?\d+\s*$/.test(text)) throw new Error(`parameter '${p.name}': '${text}' is not an integer`);
    return Number(text);
  }
  if (p.type === 'real') {
    const v = Number(text);
    if (!text.trim() || !Number.isFinite(v)) throw new Error(`parameter '${p.name}': '${text}' is not a number`);
    return v;
  }
  return text;
}

function boundNote(b) {
  const values = Array.isArray(b?.params) ? b.params.map((v, i) => [`?${i + 1}`, v]) : Object.entries(b?.params ?? {});
  if (!values.length) return null;
  return h('span', { class: 'bound' }, ' · bound ', ...values.flatMap(([k, v], i) => [i ? ', ' : '', h('code', {}, `${k} = ${JSON.stringify(v)}`)]));
}

function table(columns, rows) {
  const head = h('tr', {}, ...columns.map((c) => h('th', {}, c)));
  const body = rows.map((r) => h('tr', {}, ...r.map((v) => h('td', { class: typeof v === 'number' ? 'num' : undefined }, cell(v)))));
  return h('table', {}, h('thead', {}, head), h('tbody', {}, ...body));
}

function cell(v) {
  if (v === null) return h('span', { class: 'null' }, 'NULL');
  if (v instanceof Uint8Array) return `<${v.length} bytes>`;
  return String(v);
}

function renderPlans(statements) {
  return statements.map((st) =>
    h('div', { class: 'plan-box' },
      h('div', { class: 'result-head' }, h('strong', {}, 'Query plan'), h('span', { class: 'hint' }, statements.length > 1 ? `statement at line ${st.line}` : 'EXPLAIN QUERY PLAN')),
      st.plan.length ? planTree(st.plan) : h('p', { class: 'hint' }, 'no plan (the statement reads no table)')));
}

/** EXPLAIN QUERY PLAN rows (id, parent, detail) as nested lists: parent 0 is the root. */
export function planTree(rows) {
  const children = new Map();
  for (const r of rows) {
    if (!children.has(r.parent)) children.set(r.parent, []);
    children.get(r.parent).push(r);
  }
  const ids = new Set(rows.map((r) => r.id));
  const build = (list) => h('ul', { class: 'plan-tree' }, ...list.map((r) =>
    h('li', {}, h('span', { class: /^(SCAN|SEARCH)\b/.test(r.detail) ? `op ${r.detail.split(' ')[0].toLowerCase()}` : 'op' }, r.detail), children.has(r.id) ? build(children.get(r.id)) : null)));
  // Roots: parent 0, or a parent that is not in the plan.
  return build(rows.filter((r) => r.parent === 0 || !ids.has(r.parent)));
}
