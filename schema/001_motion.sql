-- fewimu motion database — core entities (dissertation §2.1.3, Fig. 2.1).
-- The single source of truth for every engine: the wasm module and the CLI include this
-- file with include_str!, the browser runs it through sql.js.
-- Later migrations (002_…, 003_…) add the sensor-specific <sensor>_file / <sensor>_data
-- pairs, the quadruped entities and the derived entities.

-- Controller entity: one row per motion, whatever the sensor.
CREATE TABLE IF NOT EXISTS motion (
    id          INTEGER PRIMARY KEY,
    name        TEXT    NOT NULL,
    file_type   TEXT    NOT NULL,            -- 'amc', 'bvh', 'c3d', 'trc', 'xsens', …
    source      TEXT,                        -- 'HDM05', 'CMU', 'recorded', …
    synthesized BOOLEAN NOT NULL DEFAULT FALSE
);

CREATE TABLE IF NOT EXISTS actors (
    id     INTEGER PRIMARY KEY,
    name   TEXT NOT NULL UNIQUE,
    gender TEXT CHECK (gender IN ('F', 'M')),
    height_cm REAL,
    age_years INTEGER
);

CREATE TABLE IF NOT EXISTS actors_motion (
    actor_id  INTEGER NOT NULL REFERENCES actors (id),
    motion_id INTEGER NOT NULL REFERENCES motion (id),
    PRIMARY KEY (actor_id, motion_id)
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

CREATE INDEX IF NOT EXISTS actors_motion_motion_idx ON actors_motion (motion_id);
CREATE INDEX IF NOT EXISTS keywords_parent_idx ON keywords (parent_id);
CREATE INDEX IF NOT EXISTS annotations_motion_idx ON annotations (motion_id);
CREATE INDEX IF NOT EXISTS annotations_keyword_idx ON annotations (keyword_id);
