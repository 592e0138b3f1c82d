-- Derived entity (dissertation Fig. 2.1, physics_based_features): per frame of a motion,
-- the whole-body centre of mass, the zero-moment point on the ground plane and the
-- angular momentum about the centre of mass. World frame: metres, y up.
CREATE TABLE IF NOT EXISTS physics_based_features (
    motion_id INTEGER NOT NULL REFERENCES motion (id),
    frame     INTEGER NOT NULL CHECK (frame >= 0),
    com_x_m REAL, com_y_m REAL, com_z_m REAL,
    zmp_x_m REAL, zmp_z_m REAL,
    ang_mom_x_kgm2ps REAL, ang_mom_y_kgm2ps REAL, ang_mom_z_kgm2ps REAL,
    PRIMARY KEY (motion_id, frame)
) WITHOUT ROWID;
