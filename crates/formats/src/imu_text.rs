//! IMU text exports (being written).
