-- fewimu motion database — core entities shared by the human and the quadruped schema
-- (dissertation §2.1.3, Fig. 2.1; §2.2.2, Fig. 2.7).
-- The single source of truth for every engine: the wasm module, the CLI and
-- fewimu-motiondb include this folder with include_str!, the browser runs it through
-- sql.js, and fewimu-motiondb rewrites it for PostgreSQL (see README.md, "Dialects").
-- Indexes live in the *_indexes.sql files so a database can be built without them.

-- Controller entity: one row per motion (one take), whatever the sensors. Its recordings
-- are the <sensor>_file rows that reference it.
CREATE TABLE IF NOT EXISTS motion (
    id          INTEGER PRIMARY KEY,
    name        TEXT    NOT NULL,
    file_type   TEXT    NOT NULL,            -- 'amc', 'bvh', 'c3d', 'trc', 'xsens', …
    source      TEXT,                        -- 'HDM05', 'CMU', 'recorded', …
    path        TEXT,                        -- quadruped schema: the take's folder or file
    synthesized BOOLEAN NOT NULL DEFAULT FALSE
);

-- Human subjects (the quadruped schema's subjects are `animal`, 020_quadruped.sql).
CREATE TABLE IF NOT EXISTS actors (
    id     INTEGER PRIMARY KEY,
    name   TEXT NOT NULL UNIQUE,
    gender TEXT CHECK (gender IN ('F', 'M')),
    height_cm REAL,
    age_years INTEGER
);

CREATE TABLE IF NOT EXISTS actors_motion (
    actors_id INTEGER NOT NULL REFERENCES actors (id),
    motion_id INTEGER NOT NULL REFERENCES motion (id),
    PRIMARY KEY (actors_id, motion_id)
);

-- Hierarchical annotation vocabulary: a keyword's parent is a broader keyword.
CREATE TABLE IF NOT EXISTS keywords (
    id        INTEGER PRIMARY KEY,
    keyword   TEXT    NOT NULL UNIQUE,
    parent_id INTEGER REFERENCES keywords (id)
);

CREATE TABLE IF NOT EXISTS annotations (
    id         INTEGER PRIMARY KEY,
    annotator  TEXT    NOT NULL,
    timestamp  TEXT    NOT NULL,             -- ISO 8601
    startframe INTEGER NOT NULL CHECK (startframe >= 0),
    endframe   INTEGER NOT NULL CHECK (endframe >= startframe),
    motion_id  INTEGER NOT NULL REFERENCES motion (id),
    keyword_id INTEGER NOT NULL REFERENCES keywords (id)
);
