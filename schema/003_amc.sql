-- ASF/AMC motions (dissertation Table 2.2): one amc_file per .amc, one amc_data row per
-- frame × joint with that joint's degrees of freedom (NULL where the joint has none;
-- a NULL costs SQLite one header byte). Values are as in the file: translations in
-- skeleton units, rotations in the skeleton's angle_unit, in the joint's `dof` order.
CREATE TABLE IF NOT EXISTS amc_file (
    id          INTEGER PRIMARY KEY,
    motion_id   INTEGER NOT NULL REFERENCES motion (id),
    skeleton_id INTEGER REFERENCES skeleton_misc (id),
    path        TEXT    NOT NULL,
    frame_count INTEGER NOT NULL CHECK (frame_count >= 0),
    frame_rate  REAL    NOT NULL CHECK (frame_rate > 0),   -- Hz
    sync_frame  REAL,        -- s: the time in this file that is time 0 of the motion (frame = sync_frame × frame_rate)
    angle_unit  TEXT CHECK (angle_unit IN ('deg', 'rad'))  -- the AMC's :DEGREES / :RADIANS (NULL: the ASF's)
);

-- Keyed by (amc_file_id, frame, joint_id) and clustered on that key in SQLite
-- (WITHOUT ROWID): no rowid and no second copy of the key, ~38 bytes a row.
CREATE TABLE IF NOT EXISTS amc_data (
    amc_file_id  INTEGER NOT NULL REFERENCES amc_file (id),
    frame    INTEGER NOT NULL CHECK (frame >= 0),
    joint_id INTEGER NOT NULL REFERENCES joints (id),
    tx REAL, ty REAL, tz REAL,
    rx REAL, ry REAL, rz REAL,
    l  REAL,                                 -- ASF `l` dof: change of bone length
    PRIMARY KEY (amc_file_id, frame, joint_id)
) WITHOUT ROWID;
