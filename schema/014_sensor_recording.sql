-- Live sensor recordings (the app's Sensors view, dissertation §2's IMU entities). A
-- recording is a `motion` with one `imu_file` + `imu_sensor` per sensor and its samples
-- in `imu_data`; these tables hold what those have no column for.

-- One row per recording: when it ran and, as JSON, the protocol of each port, each
-- sensor's id, body site and first packet counter, the magnetometer's unit, the
-- still-pose calibration, the decoders' counts (checksum errors, dropped packets,
-- resyncs) and the annotations as the user typed them.
CREATE TABLE IF NOT EXISTS imu_recording (
    id         INTEGER PRIMARY KEY,
    motion_id  INTEGER NOT NULL UNIQUE REFERENCES motion (id),
    started_at TEXT NOT NULL,               -- ISO 8601
    stopped_at TEXT,                        -- NULL while recording (or after a crash)
    meta       TEXT NOT NULL                -- JSON
);

-- Orientation of an IMU sample where the device sends one (Xsens MTi/MTw: the MTData2
-- quaternion), sensor frame to the device's earth frame; beside `imu_data`'s row of the
-- same file, frame and sensor.
CREATE TABLE IF NOT EXISTS imu_orientation (
    imu_file_id   INTEGER NOT NULL REFERENCES imu_file (id),
    frame     INTEGER NOT NULL CHECK (frame >= 0),
    sensor_id INTEGER NOT NULL REFERENCES imu_sensor (id),
    quat_w REAL NOT NULL, quat_x REAL NOT NULL, quat_y REAL NOT NULL, quat_z REAL NOT NULL,
    PRIMARY KEY (imu_file_id, frame, sensor_id)
) WITHOUT ROWID;
