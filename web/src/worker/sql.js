// Runs SQL text in sql.js statement by statement, so that an error names the statement
// and the line it starts on, and so that no result row is dropped without saying so.

/**
 * @param {any} db sql.js Database
 * @param {string} sql one or more statements
 * @param {{params?: any[] | Record<string, any>, maxRows?: number, isCancelled?: () => boolean}} options
 * @returns {{statements: {sql: string, line: number, columns: string[], rows: any[][], rowCount: number, truncated: boolean}[], changes: number}}
 */
export function runSql(db, sql, { params, maxRows = 10_000, isCancelled = () => false } = {}) {
  if (typeof sql !== 'string' || !sql.trim()) throw new Error('SQL error: the query is empty');
  const statements = [];
  const it = db.iterateStatements(sql);
  let offset = 0;
  let index = 0;
  const changesBefore = db.exec('SELECT total_changes()')[0].values[0][0];
  for (;;) {
    const startLine = lineAt(sql, offset + leadingSpace(sql, offset));
    let stmt;
    try {
      const next = it.next();
      if (next.done) break;
      stmt = next.value;
    } catch (err) {
      throw sqlError(err, index + 1, startLine);
    }
    index++;
    const text = stmt.getSQL();
    try {
      if (params && index === 1) stmt.bind(params);
      const columns = stmt.getColumnNames();
      const rows = [];
      let rowCount = 0;
      while (stmt.step()) {
        if (rowCount < maxRows) rows.push(stmt.get());
        rowCount++;
        if ((rowCount & 0x3fff) === 0 && isCancelled()) throw new DOMException('The query was cancelled.', 'AbortError');
      }
      statements.push({ sql: text, line: startLine, columns, rows, rowCount, truncated: rowCount > rows.length });
    } catch (err) {
      if (err instanceof DOMException) throw err;
      throw sqlError(err, index, startLine);
    } finally {
      stmt.free();
    }
    offset = sql.length - it.getRemainingSQL().length;
  }
  const changes = db.exec('SELECT total_changes()')[0].values[0][0] - changesBefore;
  return { statements, changes };
}

function leadingSpace(sql, offset) {
  const m = /^\s*/.exec(sql.slice(offset));
  return m ? m[0].length : 0;
}

function lineAt(text, offset) {
  let line = 1;
  for (let i = 0; i < offset && i < text.length; i++) if (text.charCodeAt(i) === 10) line++;
  return line;
}

function sqlError(err, statement, line) {
  const e = new Error(`SQL error in statement ${statement} (line ${line}): ${err.message}`);
  e.name = 'SqlError';
  return e;
}
