-- Skeletons (dissertation Table 2.1: joints, skeleton, skeleton_misc). One skeleton is
-- one ASF file or one BVH hierarchy; AMC and BVH files reference the skeleton their
-- channels belong to.

-- Joint (bone) names, shared by every skeleton, sensor placement and data table.
CREATE TABLE IF NOT EXISTS joints (
    id   INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE                -- 'root', 'lfemur', 'Hips', 'ShoulderR', …
);

-- One row per skeleton: the ASF header (":version", ":name", ":units", ":root") or the
-- BVH file the hierarchy came from.
CREATE TABLE IF NOT EXISTS skeleton_misc (
    id               INTEGER PRIMARY KEY,
    name             TEXT NOT NULL,
    path             TEXT,
    version          TEXT,
    mass             REAL,                   -- ASF :units mass
    length           REAL,                   -- ASF :units length (inches × 1/length = file unit)
    angle_unit       TEXT CHECK (angle_unit IN ('deg', 'rad')),
    root_order       TEXT,                   -- e.g. 'TX TY TZ RX RY RZ'
    root_axis        TEXT,                   -- e.g. 'XYZ'
    root_position_x  REAL,
    root_position_y  REAL,
    root_position_z  REAL,
    root_orientation_x REAL,
    root_orientation_y REAL,
    root_orientation_z REAL,
    documentation    TEXT
);

-- One row per bone of a skeleton: its parent, rest direction and length (ASF) or offset
-- (BVH), local axis, degrees of freedom in channel order and limits.
CREATE TABLE IF NOT EXISTS skeleton (
    skeleton_id INTEGER NOT NULL REFERENCES skeleton_misc (id),
    joint_id    INTEGER NOT NULL REFERENCES joints (id),
    parent_id   INTEGER REFERENCES joints (id),   -- NULL for the root
    direction_x REAL,                        -- ASF: unit direction of the bone
    direction_y REAL,
    direction_z REAL,
    length      REAL,                        -- ASF: bone length, file units
    offset_x    REAL,                        -- BVH: OFFSET from the parent, file units
    offset_y    REAL,
    offset_z    REAL,
    axis_x      REAL,                        -- ASF: local axis angles, angle_unit
    axis_y      REAL,
    axis_z      REAL,
    axis_order  TEXT,                        -- e.g. 'XYZ'
    dof         TEXT,                        -- channels in file order, e.g. 'rx ry rz'
    limits      TEXT,                        -- ASF limits as written, e.g. '(-160 20) (-70 70)'
    PRIMARY KEY (skeleton_id, joint_id)
);
