-- Xsens inertial recordings, human (dissertation Table 2.3: xsens_file, xsens_data,
-- name_map, bone_sens_offset) and quadruped (Table 2.6: xsens_info).

-- One row per physical sensor (quadruped Fig. 2.7: name, serial, description, and the
-- joint it is mounted on, one-to-one).
CREATE TABLE IF NOT EXISTS xsens_info (
    id          INTEGER PRIMARY KEY,
    name        TEXT    NOT NULL,
    serial      TEXT    NOT NULL UNIQUE,     -- Xsens device id, e.g. '00B41244'
    description TEXT,
    joint_id    INTEGER UNIQUE REFERENCES joints (id)
);

CREATE TABLE IF NOT EXISTS xsens_file (
    id          INTEGER PRIMARY KEY,
    motion_id   INTEGER NOT NULL REFERENCES motion (id),
    path        TEXT    NOT NULL,
    frame_count INTEGER NOT NULL CHECK (frame_count >= 0),
    frame_rate  REAL    NOT NULL CHECK (frame_rate > 0),   -- Hz
    sync_frame  REAL         -- s: the time in this file that is time 0 of the motion (frame = sync_frame × frame_rate)
);

-- One row per frame × sensor: orientation quaternion (sensor to global, w first),
-- acceleration m/s², angular rate rad/s, magnetic field in the device's arbitrary
-- units (normalised to the field at calibration). NULL where a file lacks a channel.
CREATE TABLE IF NOT EXISTS xsens_data (
    xsens_file_id   INTEGER NOT NULL REFERENCES xsens_file (id),
    frame     INTEGER NOT NULL CHECK (frame >= 0),
    sensor_id INTEGER NOT NULL REFERENCES xsens_info (id),
    sens_ornt_w REAL, sens_ornt_x REAL, sens_ornt_y REAL, sens_ornt_z REAL,
    sens_acc_x REAL, sens_acc_y REAL, sens_acc_z REAL,     -- m/s²
    sens_gyr_x REAL, sens_gyr_y REAL, sens_gyr_z REAL,     -- rad/s
    sens_mag_x REAL, sens_mag_y REAL, sens_mag_z REAL,     -- arbitrary units
    PRIMARY KEY (xsens_file_id, frame, sensor_id)
) WITHOUT ROWID;

-- Which joint of the mocap skeleton a sensor was attached to in one recording (human
-- recordings move sensors between sessions).
CREATE TABLE IF NOT EXISTS name_map (
    xsens_file_id   INTEGER NOT NULL REFERENCES xsens_file (id),
    sensor_id INTEGER NOT NULL REFERENCES xsens_info (id),
    joint_id  INTEGER NOT NULL REFERENCES joints (id),
    PRIMARY KEY (xsens_file_id, sensor_id)
);

-- Constant rotation from the bone's frame to the sensor's frame in one recording
-- (sensor-to-segment calibration), unit quaternion, w first.
CREATE TABLE IF NOT EXISTS bone_sens_offset (
    xsens_file_id   INTEGER NOT NULL REFERENCES xsens_file (id),
    sensor_id INTEGER NOT NULL REFERENCES xsens_info (id),
    q_w REAL NOT NULL, q_x REAL NOT NULL, q_y REAL NOT NULL, q_z REAL NOT NULL,
    PRIMARY KEY (xsens_file_id, sensor_id)
);
