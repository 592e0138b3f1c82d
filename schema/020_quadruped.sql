-- Quadruped-only entities (dissertation §2.2.2, Fig. 2.7, Table 2.6). They share the
-- database with the human entities: motion, annotations, keywords, joints, markers,
-- trc_*, xsens_*, bvh_* are common (see README.md).

CREATE TABLE IF NOT EXISTS animal_type (
    id   INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE                -- 'dog', 'horse', 'sheep', …
);

CREATE TABLE IF NOT EXISTS animal (
    id             INTEGER PRIMARY KEY,
    name           TEXT NOT NULL UNIQUE,     -- e.g. 'Gaia'
    type_id        INTEGER NOT NULL REFERENCES animal_type (id),
    sex            TEXT CHECK (sex IN ('F', 'M')),
    age_years      REAL,
    height_cm      REAL,                     -- at the withers
    weight_kg      REAL
);

CREATE TABLE IF NOT EXISTS animal_motion (
    animal_id INTEGER NOT NULL REFERENCES animal (id),
    motion_id INTEGER NOT NULL REFERENCES motion (id),
    PRIMARY KEY (animal_id, motion_id)
);

CREATE TABLE IF NOT EXISTS camera (
    id         INTEGER PRIMARY KEY,
    name       TEXT NOT NULL UNIQUE,
    resolution TEXT,                         -- e.g. '1920x1080'
    frame_rate REAL CHECK (frame_rate > 0)   -- Hz
);

-- Which cameras filmed a motion, and the video file of each.
CREATE TABLE IF NOT EXISTS motion_camera (
    m_id       INTEGER NOT NULL REFERENCES motion (id),
    c_id       INTEGER NOT NULL REFERENCES camera (id),
    path       TEXT,
    sync_frame REAL,        -- s: the time in this file that is time 0 of the motion (frame = sync_frame × frame_rate)
    PRIMARY KEY (m_id, c_id)
);

-- Delsys Trigno sensors: each carries an accelerometer (delsys_*) and an EMG electrode
-- (delsys_emg_*), sampled at different rates, hence the two file/data pairs.
CREATE TABLE IF NOT EXISTS delsys_info (
    id          INTEGER PRIMARY KEY,
    name        TEXT    NOT NULL,            -- e.g. 'Sensor 3'
    serial      TEXT    UNIQUE,
    description TEXT,                        -- muscle or placement
    joint_id    INTEGER REFERENCES joints (id)
);

CREATE TABLE IF NOT EXISTS delsys_file (
    id          INTEGER PRIMARY KEY,
    motion_id   INTEGER NOT NULL REFERENCES motion (id),
    path        TEXT    NOT NULL,
    frame_count INTEGER NOT NULL CHECK (frame_count >= 0),
    frame_rate  REAL    NOT NULL CHECK (frame_rate > 0),   -- Hz
    sync_frame  REAL         -- s: the time in this file that is time 0 of the motion (frame = sync_frame × frame_rate)
);

CREATE TABLE IF NOT EXISTS delsys_data (
    delsys_file_id   INTEGER NOT NULL REFERENCES delsys_file (id),
    frame     INTEGER NOT NULL CHECK (frame >= 0),
    sensor_id INTEGER NOT NULL REFERENCES delsys_info (id),
    acc_x_mps2 REAL, acc_y_mps2 REAL, acc_z_mps2 REAL,
    PRIMARY KEY (delsys_file_id, frame, sensor_id)
) WITHOUT ROWID;

CREATE TABLE IF NOT EXISTS delsys_emg_file (
    id          INTEGER PRIMARY KEY,
    motion_id   INTEGER NOT NULL REFERENCES motion (id),
    path        TEXT    NOT NULL,
    frame_count INTEGER NOT NULL CHECK (frame_count >= 0),
    frame_rate  REAL    NOT NULL CHECK (frame_rate > 0),   -- Hz
    sync_frame  REAL         -- s: the time in this file that is time 0 of the motion (frame = sync_frame × frame_rate)
);

CREATE TABLE IF NOT EXISTS delsys_emg_data (
    delsys_emg_file_id   INTEGER NOT NULL REFERENCES delsys_emg_file (id),
    frame     INTEGER NOT NULL CHECK (frame >= 0),
    sensor_id INTEGER NOT NULL REFERENCES delsys_info (id),
    emg_v     REAL,                          -- volts
    PRIMARY KEY (delsys_emg_file_id, frame, sensor_id)
) WITHOUT ROWID;
