-- C3D marker recordings (dissertation Table 2.1: c3d_file, c3d_data, markers).
-- Marker names are shared with TRC (007_trc.sql).
CREATE TABLE IF NOT EXISTS markers (
    id   INTEGER PRIMARY KEY,
    label TEXT NOT NULL UNIQUE               -- e.g. 'LFHD', 'ShoulderR'
);

CREATE TABLE IF NOT EXISTS c3d_file (
    id          INTEGER PRIMARY KEY,
    motion_id   INTEGER NOT NULL REFERENCES motion (id),
    path        TEXT    NOT NULL,
    frame_count INTEGER NOT NULL CHECK (frame_count >= 0),
    frame_rate  REAL    NOT NULL CHECK (frame_rate > 0),   -- Hz
    sync_frame  REAL,        -- s: the time in this file that is time 0 of the motion (frame = sync_frame × frame_rate)
    first_frame INTEGER,                     -- header word 4: the file's number of frame 0
    analog_rate REAL                         -- Hz, NULL without analog channels
);

-- Positions in metres (the importer converts from POINT:UNITS); residual as in the
-- file (≥ 0), −1 for an invalid point. Missing points are absent rows.
CREATE TABLE IF NOT EXISTS c3d_data (
    c3d_file_id   INTEGER NOT NULL REFERENCES c3d_file (id),
    frame     INTEGER NOT NULL CHECK (frame >= 0),
    marker_id INTEGER NOT NULL REFERENCES markers (id),
    x REAL, y REAL, z REAL,                  -- metres
    residual REAL,
    PRIMARY KEY (c3d_file_id, frame, marker_id)
) WITHOUT ROWID;
