-- Other inertial sensors the readers know (GENEActiv, Mobilise-D, generic CSV, and the
-- virtual IMUs computed from mocap), in the same <sensor>_file / <sensor>_data pattern.
CREATE TABLE IF NOT EXISTS imu_sensor (
    id          INTEGER PRIMARY KEY,
    device      TEXT NOT NULL,               -- 'GENEActiv', 'Mobilise-D', 'csv', 'virtual', …
    serial      TEXT,                        -- device serial where the file gives one
    description TEXT,
    UNIQUE (device, serial)
);

CREATE TABLE IF NOT EXISTS imu_file (
    id          INTEGER PRIMARY KEY,
    motion_id   INTEGER NOT NULL REFERENCES motion (id),
    path        TEXT    NOT NULL,
    frame_count INTEGER NOT NULL CHECK (frame_count >= 0),
    frame_rate  REAL    NOT NULL CHECK (frame_rate > 0),   -- Hz
    sync_frame  REAL         -- s: the time in this file that is time 0 of the motion (frame = sync_frame × frame_rate)
);

-- One row per sample × sensor; `joint_id` is where the sensor sat (e.g. lower back,
-- left wrist). NULL where a device lacks a channel.
CREATE TABLE IF NOT EXISTS imu_data (
    imu_file_id   INTEGER NOT NULL REFERENCES imu_file (id),
    frame     INTEGER NOT NULL CHECK (frame >= 0),
    sensor_id INTEGER NOT NULL REFERENCES imu_sensor (id),
    joint_id  INTEGER REFERENCES joints (id),
    acc_x_mps2 REAL, acc_y_mps2 REAL, acc_z_mps2 REAL,
    gyr_x_rads REAL, gyr_y_rads REAL, gyr_z_rads REAL,
    mag_x_ut REAL, mag_y_ut REAL, mag_z_ut REAL,
    temperature_c REAL,
    PRIMARY KEY (imu_file_id, frame, sensor_id)
) WITHOUT ROWID;
