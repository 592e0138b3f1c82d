-- BVH motions (human mocap and the dog mocap of the shared data): the hierarchy goes to
-- skeleton_misc/skeleton (OFFSET, CHANNELS as `dof`), the MOTION section to bvh_data,
-- one row per frame × joint as amc_data. Translations in file units, rotations in
-- degrees, in the joint's `dof` order.
CREATE TABLE IF NOT EXISTS bvh_file (
    id          INTEGER PRIMARY KEY,
    motion_id   INTEGER NOT NULL REFERENCES motion (id),
    skeleton_id INTEGER REFERENCES skeleton_misc (id),
    path        TEXT    NOT NULL,
    frame_count INTEGER NOT NULL CHECK (frame_count >= 0),
    frame_rate  REAL    NOT NULL CHECK (frame_rate > 0),   -- Hz (1 / Frame Time)
    sync_frame  REAL,        -- s: the time in this file that is time 0 of the motion (frame = sync_frame × frame_rate)
    length_unit_m REAL CHECK (length_unit_m > 0)          -- metres per file length unit read at import (NULL: cm)
);

CREATE TABLE IF NOT EXISTS bvh_data (
    bvh_file_id  INTEGER NOT NULL REFERENCES bvh_file (id),
    frame    INTEGER NOT NULL CHECK (frame >= 0),
    joint_id INTEGER NOT NULL REFERENCES joints (id),
    tx REAL, ty REAL, tz REAL,
    rx REAL, ry REAL, rz REAL,
    PRIMARY KEY (bvh_file_id, frame, joint_id)
) WITHOUT ROWID;
