-- Derived storage for full-body reconstruction (not in the dissertation).

-- A motion "knowledge base": what crates/reconstruction builds from a selection of
-- skeletal takes and serialises to bytes, stored whole so a program loads it with one
-- read. Derived and rebuildable from the takes knowledge_base_motion lists (and the build
-- parameters in params_json); `bytes` is opaque to the database, its layout is the
-- reconstruction crate's (format_version says which).
CREATE TABLE IF NOT EXISTS knowledge_base (
    id             INTEGER PRIMARY KEY,
    name           TEXT    NOT NULL UNIQUE,
    query          TEXT,                     -- the SQL that selected the motions (NULL: none)
    params_json    TEXT    NOT NULL,         -- build parameters, a JSON text
    rate_hz        REAL    NOT NULL CHECK (rate_hz > 0),
    frame_count    INTEGER NOT NULL CHECK (frame_count >= 0),
    clip_count     INTEGER NOT NULL CHECK (clip_count >= 0),
    mirrored       BOOLEAN NOT NULL,         -- mirrored copies of the takes were added
    format_version INTEGER NOT NULL,         -- the layout of `bytes`
    created        TEXT    NOT NULL,         -- ISO 8601
    build_ms       REAL,                     -- how long the build took, ms
    bytes          BLOB    NOT NULL
);

-- Which takes went into a knowledge base: one row per (motion, <sensor>_file row).
-- file_table is 'amc_file' or 'bvh_file'; file_id is the row in that table (no
-- REFERENCES, as for frame_blob: the table varies).
CREATE TABLE IF NOT EXISTS knowledge_base_motion (
    kb_id      INTEGER NOT NULL REFERENCES knowledge_base (id),
    motion_id  INTEGER NOT NULL REFERENCES motion (id),
    file_table TEXT    NOT NULL,
    file_id    INTEGER NOT NULL,
    frames     INTEGER NOT NULL CHECK (frames >= 0),   -- frames of the take that went in
    PRIMARY KEY (kb_id, motion_id, file_table, file_id)
);
