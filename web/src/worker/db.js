// The worker's side of the motion database: which SQLite image is open, the copy of it
// kept in this browser (OPFS, or IndexedDB where OPFS is missing), the console's queries
// with paging and EXPLAIN, and import through the wasm module.
//
// - On start, a copy saved in this browser wins; otherwise the image the user chose last,
//   or the first entry of db/index.json (fetched relative to the page), or an empty
//   database made from the schema when there is no index (a dev build).
// - After every change (a statement that changed rows or the schema, an import, an
//   opened file) the whole database is exported and written to the browser's storage
//   before the request answers, so a worker that is terminated to cancel a query loses
//   nothing that was committed.
import * as fewimu from 'fewimu';
import { runSql } from './sql.js';

const DB_FILE = 'fewimu.sqlite';
const STATE_FILE = 'fewimu-state.json';
const PAGE_SIZE = 100;

/** @type {{SQL: any, db: any, dbBase: string, store: any, images: any[], indexNote: string | null, origin: any, modified: boolean, restored: boolean, bytes: number, savedAt: string | null, warning: string | null, migration: string | null, cursors: Map<number, {sql: string, params: any}>, nextCursor: number}} */
const state = {
  SQL: null,
  db: null,
  dbBase: '',
  store: null,
  images: [],
  indexNote: null,
  origin: null,
  modified: false,
  restored: false,
  bytes: 0,
  savedAt: null,
  warning: null,
  migration: null,
  cursors: new Map(),
  nextCursor: 1,
};

export function currentDb() {
  if (!state.db) throw new Error('the database is not open yet');
  return state.db;
}

// ---------------------------------------------------------------- start and images

/** Opens the database the app starts with (once per worker) and describes it. */
export async function startDatabase(SQL, { dbBase, storage, restart = false } = {}, ctx) {
  if (state.db) return describe();
  state.SQL = SQL;
  state.dbBase = dbBase ?? new URL('../db/', self.location.href).href;
  state.store = await openStore(storage);
  await loadIndex();
  let saved = null;
  try {
    saved = await state.store.load();
  } catch (err) {
    state.warning = `the copy saved in this browser could not be read (${err.message})`;
  }
  if (saved?.modified && saved.bytes) {
    try {
      replaceDb(...openBytes(saved.bytes, 'the copy saved in this browser'));
      state.origin = saved.origin ?? defaultOrigin();
      state.modified = true;
      state.restored = !restart;
      state.bytes = saved.bytes.length;
      state.savedAt = saved.savedAt ?? null;
      return describe();
    } catch (err) {
      state.warning = `${err.message}; opened the image instead`;
    }
  }
  const wanted = saved?.origin;
  let origin = defaultOrigin();
  if (wanted?.kind === 'empty') origin = wanted;
  else if (wanted?.kind === 'image' && state.images.some((e) => e.file === wanted.file)) origin = imageOrigin(wanted.file);
  try {
    await openOrigin(origin, ctx);
  } catch (err) {
    state.warning = `${err.message}; opened an empty database instead`;
    await openOrigin({ kind: 'empty' }, ctx);
  }
  return describe();
}

/** Opens one entry of db/index.json; the copy saved in this browser is dropped. */
export async function openImage({ file }, ctx) {
  await openOrigin(file ? imageOrigin(file) : { kind: 'empty' }, ctx);
  await saveState();
  return describe();
}

/** Opens SQLite bytes the user chose (kept in this browser at once: they exist nowhere else). */
export async function openFile({ bytes, name }) {
  replaceDb(...openBytes(new Uint8Array(bytes), name ?? 'database'));
  state.origin = { kind: 'file', file: name, title: name ?? 'local file', synthesized: null };
  state.restored = false;
  state.bytes = bytes.byteLength;
  await persist();
  return describe();
}

/** Drops the copy saved in this browser and reopens the image it started from. */
export async function discardLocal(_payload, ctx) {
  const origin = state.origin?.kind === 'image' || state.origin?.kind === 'empty' ? state.origin : defaultOrigin();
  await openOrigin(origin.kind === 'image' && !state.images.some((e) => e.file === origin.file) ? defaultOrigin() : origin, ctx);
  await saveState();
  return describe();
}

export function exportBytes() {
  return currentDb().export();
}

async function loadIndex() {
  state.images = [];
  state.indexNote = null;
  const url = new URL('index.json', state.dbBase);
  try {
    const response = await fetch(url, { cache: 'no-cache' });
    if (!response.ok) throw new Error(`HTTP ${response.status}`);
    const list = JSON.parse(await response.text());
    if (!Array.isArray(list)) throw new Error('not a list');
    state.images = list.filter((e) => typeof e?.file === 'string' && insideBase(e.file)).map((e) => ({
      file: e.file,
      title: typeof e.title === 'string' ? e.title : e.file,
      synthesized: e.synthesized === true,
      bytes: Number.isFinite(e.bytes) ? e.bytes : null,
    }));
  } catch (err) {
    state.indexNote = `no database images in this build (db/index.json: ${err.message})`;
  }
}

function insideBase(file) {
  const url = new URL(file, state.dbBase);
  return url.href.startsWith(state.dbBase) && !file.includes('..');
}

function defaultOrigin() {
  return state.images.length ? imageOrigin(state.images[0].file) : { kind: 'empty' };
}

function imageOrigin(file) {
  const entry = state.images.find((e) => e.file === file);
  if (!entry) throw new Error(`${file}: not one of the database images of db/index.json`);
  return { kind: 'image', file: entry.file, title: entry.title, synthesized: entry.synthesized };
}

async function openOrigin(origin, ctx) {
  if (origin.kind === 'empty') {
    const db = new state.SQL.Database();
    db.exec(fewimu.schemaSql());
    replaceDb(db);
    state.bytes = 0;
  } else {
    const bytes = await fetchImage(origin.file, ctx);
    replaceDb(...openBytes(bytes, origin.file));
    state.bytes = bytes.length;
  }
  state.origin = origin.kind === 'empty' ? { kind: 'empty', title: 'Empty database', synthesized: null } : origin;
  state.modified = false;
  state.restored = false;
  state.savedAt = null;
}

async function fetchImage(file, ctx) {
  try {
    return await fetchImageOnce(file, ctx);
  } catch (err) {
    if (err.name === 'AbortError' || !(err instanceof TypeError)) throw err;
    // A first visit fetches the image while the service worker's install fetches it for
    // its precache; Chromium can fail one of two such reads of one URL ("network
    // error"). Once more, past the HTTP cache.
    return fetchImageOnce(file, ctx, { cache: 'no-store' });
  }
}

async function fetchImageOnce(file, ctx, init = {}) {
  const response = await fetch(new URL(file, state.dbBase), init);
  if (!response.ok) throw new Error(`db/${file}: HTTP ${response.status} ${response.statusText}`);
  const total = Number(response.headers.get('content-length')) || state.images.find((e) => e.file === file)?.bytes || 0;
  if (!response.body) return new Uint8Array(await response.arrayBuffer());
  const reader = response.body.getReader();
  const chunks = [];
  let loaded = 0;
  let lastReport = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    chunks.push(value);
    loaded += value.length;
    if (loaded - lastReport > 1 << 20) {
      lastReport = loaded;
      ctx?.progress({ phase: 'download', file, loaded, total });
    }
  }
  const bytes = new Uint8Array(loaded);
  let at = 0;
  for (const c of chunks) {
    bytes.set(c, at);
    at += c.length;
  }
  return bytes;
}

/** An SQLite image as a sql.js database, migrated to this schema: `[db, note]`, the note
 * saying what the migration did (null when the image was current). */
function openBytes(bytes, name) {
  let db;
  try {
    db = new state.SQL.Database(bytes);
    db.exec('PRAGMA schema_version'); // fails on anything that is not an SQLite image
  } catch (err) {
    db?.close();
    throw new Error(`${name}: not an SQLite database (${err.message})`);
  }
  try {
    const migration = fewimu.migrateDatabase(db);
    return [db, migration.summary ? `${name}: ${migration.summary}` : null];
  } catch (err) {
    db.close();
    throw new Error(`${name}: ${err.message}`);
  }
}

function replaceDb(db, migration = null) {
  state.db?.close();
  state.db = db;
  state.cursors.clear();
  state.warning = null;
  state.migration = migration;
}

/** What the Library shows about the open database. */
export function describe() {
  const db = currentDb();
  let motions = null;
  try {
    const [total, synthesized] = db.exec('SELECT count(*), coalesce(sum(synthesized = 1), 0) FROM motion')[0].values[0];
    motions = { total, synthesized };
  } catch {
    // not a fewimu database: no motion table
  }
  return {
    kind: state.origin.kind,
    file: state.origin.file ?? null,
    title: state.origin.title ?? state.origin.file ?? 'database',
    synthesized: state.origin.synthesized ?? null,
    bytes: state.bytes,
    motions,
    modified: state.modified,
    restored: state.restored,
    savedAt: state.savedAt,
    storage: state.store.kind,
    images: state.images,
    indexNote: state.indexNote,
    warning: [state.migration, state.warning].filter(Boolean).join('; ') || null,
  };
}

export function tables() {
  const db = currentDb();
  const res = db.exec("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
  const names = res.length ? res[0].values.map((r) => r[0]) : [];
  return names.map((name) => ({ name, rows: db.exec(`SELECT count(*) FROM "${name.replaceAll('"', '""')}"`)[0].values[0][0] }));
}

// ---------------------------------------------------------------- persistence

/** Saves the database after a change made outside this module (a stored knowledge
 * base, say). */
export async function saveChanges() {
  await persist();
}

/** Writes the whole database to this browser's storage (after a change). */
async function persist() {
  const bytes = currentDb().export();
  state.savedAt = new Date().toISOString();
  state.modified = true;
  state.bytes = bytes.length;
  try {
    await state.store.save({ origin: state.origin, modified: true, savedAt: state.savedAt }, bytes);
    state.warning = null;
  } catch (err) {
    state.warning = `the change could not be saved in this browser (${err.message}): download the database to keep it`;
  }
}

/** Remembers which image is open, with no local copy. */
async function saveState() {
  try {
    await state.store.save({ origin: state.origin, modified: false, savedAt: null }, null);
  } catch (err) {
    state.warning = `this browser's storage could not be updated (${err.message})`;
  }
}

async function openStore(prefer) {
  if (prefer !== 'indexeddb' && navigator.storage?.getDirectory) {
    try {
      return new OpfsStore(await navigator.storage.getDirectory());
    } catch {
      // no OPFS here (e.g. some private modes): IndexedDB below
    }
  }
  if (typeof indexedDB !== 'undefined') {
    try {
      return await IdbStore.open();
    } catch {
      // IndexedDB refused too
    }
  }
  return new NoStore();
}

/** Origin private file system: the image as fewimu.sqlite, the state as JSON beside it.
 * createWritable() writes to a swap file that replaces the old one on close(), so a
 * worker terminated mid-write leaves the previous copy intact. */
class OpfsStore {
  kind = 'OPFS';

  constructor(dir) {
    this.dir = dir;
  }

  async load() {
    const stateFile = await this.#file(STATE_FILE);
    if (!stateFile) return null;
    const saved = JSON.parse(await stateFile.text());
    if (saved.modified) {
      const dbFile = await this.#file(DB_FILE);
      saved.bytes = dbFile ? new Uint8Array(await dbFile.arrayBuffer()) : null;
    }
    return saved;
  }

  async save(saved, bytes) {
    if (bytes) await this.#write(DB_FILE, bytes);
    await this.#write(STATE_FILE, JSON.stringify(saved));
    if (!bytes) await this.dir.removeEntry(DB_FILE).catch(() => {});
  }

  async #file(name) {
    try {
      return await (await this.dir.getFileHandle(name)).getFile();
    } catch (err) {
      if (err.name === 'NotFoundError') return null;
      throw err;
    }
  }

  async #write(name, data) {
    const handle = await this.dir.getFileHandle(name, { create: true });
    if (handle.createWritable) {
      const w = await handle.createWritable();
      await w.write(data);
      await w.close();
      return;
    }
    const access = await handle.createSyncAccessHandle(); // Safari's workers before 17
    try {
      const bytes = typeof data === 'string' ? new TextEncoder().encode(data) : data;
      access.truncate(0);
      access.write(bytes, { at: 0 });
      access.flush();
    } finally {
      access.close();
    }
  }
}

/** IndexedDB: one record holds the state and the bytes, written in one transaction. */
class IdbStore {
  kind = 'IndexedDB';

  static open() {
    return new Promise((resolve, reject) => {
      const req = indexedDB.open('fewimu', 1);
      req.onupgradeneeded = () => req.result.createObjectStore('database');
      req.onsuccess = () => resolve(new IdbStore(req.result));
      req.onerror = () => reject(req.error);
    });
  }

  constructor(idb) {
    this.idb = idb;
  }

  load() {
    return this.#run('readonly', (store) => store.get('current'));
  }

  save(saved, bytes) {
    return this.#run('readwrite', (store) => store.put({ ...saved, bytes: bytes ?? null }, 'current'));
  }

  #run(mode, fn) {
    return new Promise((resolve, reject) => {
      const tx = this.idb.transaction('database', mode);
      const req = fn(tx.objectStore('database'));
      tx.oncomplete = () => resolve(req.result ?? null);
      tx.onerror = () => reject(tx.error);
      tx.onabort = () => reject(tx.error ?? new Error('IndexedDB transaction aborted'));
    });
  }
}

class NoStore {
  kind = null;

  async load() {
    return null;
  }

  async save() {
    throw new Error('this browser offers neither OPFS nor IndexedDB');
  }
}

// ---------------------------------------------------------------- queries

/** The saved queries of schema/queries/ (wasm `savedQueries`) and, as queries of the
 * `dissertation` schema without parameters, the dissertation's queries as printed (wasm
 * `dissertationQueries`); [] in a build without them. */
export function savedQueries() {
  if (typeof fewimu.savedQueries !== 'function') return [];
  const printed = fewimu.dissertationQueries().map((q) => ({
    name: `dissertation:${q.id}`,
    title: `${q.id}: ${q.title}`,
    description: `As the dissertation prints it (${q.id.startsWith('quadruped') ? '§2.2.3.2' : '§2.1.4.2'}): literal values, its attribute names (schema/dissertation/queries.sql).`,
    schema: 'dissertation',
    params: [],
    sql: q.sql,
  }));
  return [...fewimu.savedQueries(), ...printed];
}

/** The statement and values to run: a saved query's values bound by the wasm module
 * (`bindSavedQuery` checks and converts them), or the text with the values given. */
export function bound({ sql, params, saved }) {
  if (saved) {
    if (typeof fewimu.bindSavedQuery !== 'function') throw new Error('this build has no saved queries');
    const b = fewimu.bindSavedQuery(saved.name, saved.values ?? {});
    return { sql: b.sql, params: b.params };
  }
  return { sql, params };
}

/** Runs the console's SQL: every row counted here, the first page sent; a change is
 * saved in this browser before the answer. */
export async function query(payload, ctx) {
  const db = currentDb();
  const b = bound(payload);
  const pageSize = payload.pageSize ?? PAGE_SIZE;
  state.cursors.clear();
  const t0 = performance.now();
  const out = runSql(db, b.sql, { params: b.params, maxRows: pageSize, isCancelled: ctx.isCancelled });
  const ms = performance.now() - t0;
  out.statements.forEach((st, i) => {
    // Other pages re-run the statement, which is only safe when it changed nothing.
    if (st.columns.length && st.rowCount > pageSize && !st.modified) {
      st.cursor = state.nextCursor++;
      state.cursors.set(st.cursor, { sql: st.sql, params: i === 0 ? b.params : undefined });
    }
  });
  const changed = out.changes > 0 || out.schemaChanged;
  if (changed) await persist();
  return { ...out, ms, pageSize, bound: b, changed, database: describe(), tables: changed ? tables() : null };
}

/** Another page of a result of the last query (its statement runs again). */
export function page({ cursor, offset, pageSize = PAGE_SIZE }, ctx) {
  const c = state.cursors.get(cursor);
  if (!c) throw new Error('this result is no longer available (the database was reopened or another query ran): run the query again');
  const t0 = performance.now();
  const out = runSql(currentDb(), c.sql, { params: c.params, offset, maxRows: pageSize, isCancelled: ctx.isCancelled });
  return { ...out.statements[0], cursor, ms: performance.now() - t0, pageSize };
}

/** EXPLAIN QUERY PLAN of each statement, with the same bound values. Rows are
 * [id, parent, notused, detail]. */
export function explain(payload, ctx) {
  const b = bound(payload);
  const out = runSql(currentDb(), b.sql, { params: b.params, explain: true, isCancelled: ctx.isCancelled });
  return out.statements.map((st) => ({ sql: st.sql, line: st.line, plan: st.rows.map(([id, parent, , detail]) => ({ id, parent, detail })) }));
}

/** Runs SQL for callers other than the console (tests, other sections); saves changes. */
export async function sql({ sql: text, params, maxRows, offset }, ctx) {
  const out = runSql(currentDb(), text, { params, maxRows, offset, isCancelled: ctx.isCancelled });
  if (out.changes > 0 || out.schemaChanged) await persist();
  return out;
}

// ---------------------------------------------------------------- import

/** Imports dropped files through the wasm module (`importFiles`), then saves. */
export async function importFiles({ paths, contents, subjects = 'human' }, ctx) {
  if (typeof fewimu.importFiles !== 'function') throw new Error('importFiles: this build of the wasm module has no importer');
  if (!Array.isArray(paths) || !Array.isArray(contents) || paths.length !== contents.length) {
    throw new TypeError('importFiles: paths and contents must be arrays of the same length');
  }
  const db = currentDb();
  ctx.progress({ phase: 'import', files: paths.length, bytes: contents.reduce((n, c) => n + c.byteLength, 0) });
  const changesBefore = db.exec('SELECT total_changes()')[0].values[0][0];
  const t0 = performance.now();
  const options = { timestamp: new Date().toISOString(), subjects };
  const summary = fewimu.importFiles(db, paths, contents, options);
  summary.seconds = (performance.now() - t0) / 1000;
  const changed = db.exec('SELECT total_changes()')[0].values[0][0] !== changesBefore;
  if (changed) {
    ctx.progress({ phase: 'save' });
    await persist();
  }
  state.cursors.clear();
  return { summary, changed, tables: tables(), database: describe() };
}
