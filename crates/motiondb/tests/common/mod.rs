//! Helpers shared by the test files: reading `schema/` from disk (tests only).
#![allow(dead_code)]

use std::path::PathBuf;

/// `schema/` of the workspace.
pub fn schema_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../schema")
}

/// The `*.sql` files of `schema/`, sorted by name, with their text.
pub fn schema_files_on_disk() -> Vec<(String, String)> {
    let mut files: Vec<(String, String)> = std::fs::read_dir(schema_dir())
        .expect("schema/ exists")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "sql"))
        .map(|p| {
            let name = p.file_name().expect("name").to_string_lossy().into_owned();
            let text = std::fs::read_to_string(&p).expect("readable");
            (name, text)
        })
        .collect();
    files.sort();
    files
}

/// The significant words of SQL text (comments stripped; the schema's strings hold no `--`).
/// Words.
pub fn words(sql: &str) -> Vec<String> {
    sql.lines()
        .map(|l| l.split("--").next().unwrap_or(""))
        .flat_map(|l| {
            l.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .filter(|w| !w.is_empty())
                .map(str::to_owned)
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Names following `CREATE <what> IF NOT EXISTS` in the text.
pub fn created(sql: &str, what: &str) -> Vec<String> {
    let w = words(sql);
    let mut out = Vec::new();
    for i in 0..w.len().saturating_sub(5) {
        if w[i] == "CREATE"
            && w[i + 1] == what
            && w[i + 2] == "IF"
            && w[i + 3] == "NOT"
            && w[i + 4] == "EXISTS"
        {
            out.push(w[i + 5].clone());
        }
    }
    out
}
