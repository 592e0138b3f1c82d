// Database benchmark cases shared by Node and the browser page (sql.js): each saved query
// with and without the secondary indexes, and bulk frame retrieval into a Float32Array
// through sql.js's row API (the baseline: stmt.step()/get() per row) and through the
// frame_blob layout (one read per take). Times are medians of `runs`.

function median(xs) {
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.floor(s.length / 2)];
}

function rowsOf(db, sql, params) {
  const st = db.prepare(sql);
  try {
    st.bind(params);
    let n = 0;
    while (st.step()) {
      st.get();
      n++;
    }
    return n;
  } finally {
    st.free();
  }
}

export function savedQueryTimes(db, fewimu, now, runs = 5) {
  const out = [];
  for (const q of fewimu.savedQueries()) {
    const { sql, params } = fewimu.bindSavedQuery(q.name, {});
    let rows = 0;
    const ms = [];
    for (let i = 0; i < runs; i++) {
      const t = now();
      rows = rowsOf(db, sql, params);
      ms.push(now() - t);
    }
    out.push({ query: q.name, rows, ms: median(ms) });
  }
  return out;
}

export function dropIndexes(db) {
  const names = db.exec("SELECT name FROM sqlite_master WHERE type = 'index' AND sql IS NOT NULL")[0]?.values ?? [];
  for (const [n] of names) db.exec(`DROP INDEX ${n}`);
  return names.length;
}

// Loads `takes` AMC takes into one Float32Array each way; rows/s counts amc_data rows.
export function retrieval(db, now, takes = 100) {
  const files = db.exec(`SELECT f.id FROM amc_file f JOIN frame_blob b ON b.file_table = 'amc_file' AND b.file_id = f.id ORDER BY f.id LIMIT ${takes}`)[0]?.values.map((r) => r[0]) ?? [];
  if (!files.length) return null;
  const rows = db.exec(`SELECT count(*) FROM amc_data WHERE amc_file_id IN (${files.join(',')})`)[0].values[0][0];
  // Baseline: sql.js's row API, one get() per amc_data row, values copied into the array.
  let t = now();
  let check1 = 0;
  const st = db.prepare('SELECT tx, ty, tz, rx, ry, rz FROM amc_data WHERE amc_file_id = ? ORDER BY frame, joint_id');
  for (const id of files) {
    st.bind([id]);
    const chunks = [];
    let n = 0;
    let buf = new Float32Array(6 * 4096);
    while (st.step()) {
      const r = st.get();
      if (6 * (n + 1) > buf.length) {
        chunks.push(buf);
        buf = new Float32Array(buf.length);
        n = 0;
      }
      for (let c = 0; c < 6; c++) buf[6 * n + c] = r[c] ?? NaN;
      n++;
    }
    st.reset();
    check1 += chunks.length * buf.length + 6 * n;
  }
  st.free();
  const rowApiS = (now() - t) / 1e3;
  // The frame blob: one read per take, the bytes viewed as float32.
  t = now();
  let check2 = 0;
  const sb = db.prepare("SELECT data FROM frame_blob WHERE file_table = 'amc_file' AND file_id = ?");
  for (const id of files) {
    sb.bind([id]);
    sb.step();
    const bytes = sb.get()[0];
    const f = new Float32Array(bytes.buffer, bytes.byteOffset, bytes.byteLength / 4);
    check2 += f.length;
    sb.reset();
  }
  sb.free();
  const blobS = (now() - t) / 1e3;
  return { takes: files.length, rows, rowApiRowsPerS: rows / rowApiS, blobRowsPerS: rows / blobS, ratio: rowApiS / blobS, check: check1 > 0 && check2 > 0 };
}

export function formatDb(r, title) {
  const lines = [`\n${title}`];
  lines.push(`  image ${(r.imageBytes / 2 ** 20).toFixed(1)} MiB, ${r.amcRows} amc_data rows, opened in ${r.openMs.toFixed(0)} ms`);
  lines.push('  query                    rows   ms (indexes)  ms (none)   ratio');
  for (let i = 0; i < r.with.length; i++) {
    const a = r.with[i];
    const b = r.without[i];
    lines.push(`  ${a.query.padEnd(22)} ${String(a.rows).padStart(7)} ${a.ms.toFixed(2).padStart(12)} ${b.ms.toFixed(2).padStart(10)} ${(b.ms / Math.max(a.ms, 1e-3)).toFixed(2).padStart(7)}`);
  }
  if (r.retrieval) {
    const x = r.retrieval;
    lines.push(`  bulk retrieval of ${x.takes} takes (${x.rows} amc_data rows) into Float32Array:`);
    lines.push(`    sql.js row API (stmt.step/get)   ${(x.rowApiRowsPerS / 1e6).toFixed(2)} M rows/s   1.00`);
    lines.push(`    frame_blob                       ${(x.blobRowsPerS / 1e6).toFixed(2)} M rows/s   ${x.ratio.toFixed(1)}`);
  }
  return lines.join('\n');
}

export function runDb(SQL, fewimu, bytes, now) {
  let t = now();
  const db = new SQL.Database(bytes);
  const openMs = now() - t;
  try {
    const amcRows = db.exec('SELECT count(*) FROM amc_data')[0].values[0][0];
    const withIdx = savedQueryTimes(db, fewimu, now);
    const retr = retrieval(db, now);
    dropIndexes(db);
    const without = savedQueryTimes(db, fewimu, now);
    return { imageBytes: bytes.length, amcRows, openMs, with: withIdx, without, retrieval: retr };
  } finally {
    db.close();
  }
}
