-- C3D content beyond the points (dissertation Table 2.3 stores points only): analog
-- channels (force plates, EMG, accelerometers sampled by the mocap system), events and
-- force-platform geometry, so nothing the file holds is lost on import.

-- One row per analog channel of a file (ANALOG:LABELS, UNITS; the scaled values are in
-- c3d_analog_data, already in `unit`).
CREATE TABLE IF NOT EXISTS c3d_analog_channel (
    c3d_file_id INTEGER NOT NULL REFERENCES c3d_file (id),
    channel INTEGER NOT NULL CHECK (channel >= 0),   -- 0-based, file order
    label   TEXT    NOT NULL,
    unit    TEXT,
    PRIMARY KEY (c3d_file_id, channel)
);

-- One row per analog sample × channel; `sample` counts analog samples from the first
-- (analog_rate in c3d_file; a point frame spans rate ratio samples).
CREATE TABLE IF NOT EXISTS c3d_analog_data (
    c3d_file_id INTEGER NOT NULL REFERENCES c3d_file (id),
    sample  INTEGER NOT NULL CHECK (sample >= 0),
    channel INTEGER NOT NULL CHECK (channel >= 0),
    value   REAL,
    PRIMARY KEY (c3d_file_id, sample, channel)
) WITHOUT ROWID;

-- EVENT group (and header events): foot strikes, toe-offs, …
CREATE TABLE IF NOT EXISTS c3d_event (
    id          INTEGER PRIMARY KEY,
    c3d_file_id     INTEGER NOT NULL REFERENCES c3d_file (id),
    label       TEXT    NOT NULL,            -- 'Foot Strike', 'Foot Off', …
    context     TEXT,                        -- 'Left', 'Right', 'General'
    time_s      REAL    NOT NULL,
    frame       INTEGER                      -- point frame, counted from the file's first
);

-- FORCE_PLATFORM group: type, corners (m) and origin (file units) per plate.
CREATE TABLE IF NOT EXISTS c3d_force_platform (
    c3d_file_id  INTEGER NOT NULL REFERENCES c3d_file (id),
    platform INTEGER NOT NULL CHECK (platform >= 0),
    type     INTEGER NOT NULL,
    corners  TEXT,                           -- 12 numbers, '…,…', metres
    origin   TEXT,                           -- 3 numbers, as the file gives them
    PRIMARY KEY (c3d_file_id, platform)
);
