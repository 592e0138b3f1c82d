-- B-tree indexes on the keys of the human and shared entities (dissertation §2.1.5.1).
-- Leave this file (and 920_quadruped_indexes.sql) out to build the database without
-- them, for the Table 2.4 comparison; fewimu-motiondb's `Indexes::Without` does that.
--
-- Primary keys are indexed by the engines themselves: SQLite stores a table by its
-- INTEGER PRIMARY KEY (rowid) or, for WITHOUT ROWID tables, by its composite key, and
-- keeps an automatic unique index for any other PRIMARY KEY or UNIQUE; PostgreSQL
-- builds a unique B-tree index for every PRIMARY KEY and UNIQUE. So this file indexes
-- each foreign-key column that is not already the leading column of such a key.
-- (The motiondb tests check that from the DDL.)

-- 001_motion.sql
CREATE INDEX IF NOT EXISTS actors_motion_motion_idx ON actors_motion (motion_id);
CREATE INDEX IF NOT EXISTS keywords_parent_idx ON keywords (parent_id);
CREATE INDEX IF NOT EXISTS annotations_motion_idx ON annotations (motion_id);
CREATE INDEX IF NOT EXISTS annotations_keyword_idx ON annotations (keyword_id);

-- 002_skeleton.sql
CREATE INDEX IF NOT EXISTS skeleton_joint_idx ON skeleton (joint_id);
CREATE INDEX IF NOT EXISTS skeleton_parent_idx ON skeleton (parent_id);

-- 003_amc.sql
CREATE INDEX IF NOT EXISTS amc_file_motion_idx ON amc_file (motion_id);
CREATE INDEX IF NOT EXISTS amc_file_skeleton_idx ON amc_file (skeleton_id);
CREATE INDEX IF NOT EXISTS amc_data_joint_idx ON amc_data (joint_id);

-- 004_c3d.sql
CREATE INDEX IF NOT EXISTS c3d_file_motion_idx ON c3d_file (motion_id);
CREATE INDEX IF NOT EXISTS c3d_data_marker_idx ON c3d_data (marker_id);

-- 011_c3d_analog.sql (the other tables' keys lead with c3d_file_id)
CREATE INDEX IF NOT EXISTS c3d_event_file_idx ON c3d_event (c3d_file_id);

-- 012_sources.sql
CREATE INDEX IF NOT EXISTS source_file_motion_idx ON source_file (motion_id);

-- 013_knowledge_base.sql (knowledge_base_motion.kb_id leads the primary key)
CREATE INDEX IF NOT EXISTS knowledge_base_motion_motion_idx ON knowledge_base_motion (motion_id);

-- 005_xsens.sql (xsens_info.joint_id is UNIQUE, hence indexed)
CREATE INDEX IF NOT EXISTS xsens_file_motion_idx ON xsens_file (motion_id);
CREATE INDEX IF NOT EXISTS xsens_data_sensor_idx ON xsens_data (sensor_id);
CREATE INDEX IF NOT EXISTS name_map_sensor_idx ON name_map (sensor_id);
CREATE INDEX IF NOT EXISTS name_map_joint_idx ON name_map (joint_id);
CREATE INDEX IF NOT EXISTS bone_sens_offset_sensor_idx ON bone_sens_offset (sensor_id);

-- 006_bvh.sql
CREATE INDEX IF NOT EXISTS bvh_file_motion_idx ON bvh_file (motion_id);
CREATE INDEX IF NOT EXISTS bvh_file_skeleton_idx ON bvh_file (skeleton_id);
CREATE INDEX IF NOT EXISTS bvh_data_joint_idx ON bvh_data (joint_id);

-- 007_trc.sql
CREATE INDEX IF NOT EXISTS trc_file_motion_idx ON trc_file (motion_id);
CREATE INDEX IF NOT EXISTS trc_data_marker_idx ON trc_data (marker_id);

-- 008_imu.sql
CREATE INDEX IF NOT EXISTS imu_file_motion_idx ON imu_file (motion_id);
CREATE INDEX IF NOT EXISTS imu_data_sensor_idx ON imu_data (sensor_id);
CREATE INDEX IF NOT EXISTS imu_data_joint_idx ON imu_data (joint_id);
CREATE INDEX IF NOT EXISTS imu_orientation_sensor_idx ON imu_orientation (sensor_id); -- 014_sensor_recording.sql

-- 009_physics.sql: motion_id leads the primary key.
