-- B-tree indexes on the keys of the quadruped-only entities (020_quadruped.sql); the
-- same rule as 900_indexes.sql: every foreign-key column that no primary key or UNIQUE
-- constraint already leads.
CREATE INDEX IF NOT EXISTS animal_animal_type_idx ON animal (type_id);
CREATE INDEX IF NOT EXISTS animal_motion_motion_idx ON animal_motion (motion_id);
CREATE INDEX IF NOT EXISTS motion_camera_camera_idx ON motion_camera (c_id);
CREATE INDEX IF NOT EXISTS delsys_info_joint_idx ON delsys_info (joint_id);
CREATE INDEX IF NOT EXISTS delsys_file_motion_idx ON delsys_file (motion_id);
CREATE INDEX IF NOT EXISTS delsys_data_sensor_idx ON delsys_data (sensor_id);
CREATE INDEX IF NOT EXISTS delsys_emg_file_motion_idx ON delsys_emg_file (motion_id);
CREATE INDEX IF NOT EXISTS delsys_emg_data_sensor_idx ON delsys_emg_data (sensor_id);
