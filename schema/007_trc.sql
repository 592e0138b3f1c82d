-- TRC marker trajectories (quadruped Table 2.6: trc_file, trc_data, markers; also the
-- OpenSim human files). Markers are the table of 004_c3d.sql.
CREATE TABLE IF NOT EXISTS trc_file (
    id          INTEGER PRIMARY KEY,
    motion_id   INTEGER NOT NULL REFERENCES motion (id),
    path        TEXT    NOT NULL,
    frame_count INTEGER NOT NULL CHECK (frame_count >= 0),
    frame_rate  REAL    NOT NULL CHECK (frame_rate > 0),   -- Hz (DataRate)
    sync_frame  REAL,        -- s: the time in this file that is time 0 of the motion (frame = sync_frame × frame_rate)
    first_frame INTEGER,                     -- the file's Frame# of its first row
    units       TEXT                         -- Units as declared by the file
);

-- Positions in metres (the importer converts from `units`); missing points are absent rows.
CREATE TABLE IF NOT EXISTS trc_data (
    trc_file_id   INTEGER NOT NULL REFERENCES trc_file (id),
    frame     INTEGER NOT NULL CHECK (frame >= 0),
    marker_id INTEGER NOT NULL REFERENCES markers (id),
    x REAL, y REAL, z REAL,                  -- metres
    PRIMARY KEY (trc_file_id, frame, marker_id)
) WITHOUT ROWID;
