-- title: Synchronized C3D data
-- description: The C3D marker positions of a take that was also recorded as AMC, with each C3D frame mapped onto the AMC's frame numbers through both files' sync frames (seconds: a file's frame f is at time f / frame_rate − sync_frame) (dissertation §2.1.4, query 5).
-- schema: human
-- param: motion text = HDM_dg_06-03_03_120
-- param: marker text = Daniel:LFHD
SELECT m.name AS motion,
       d.frame AS c3d_frame,
       CAST(round((d.frame / cf.frame_rate - coalesce(cf.sync_frame, 0) + coalesce(af.sync_frame, 0)) * af.frame_rate) AS INTEGER) AS amc_frame,
       mk.label AS marker, d.x, d.y, d.z
FROM motion m
JOIN c3d_file cf ON cf.motion_id = m.id
JOIN amc_file af ON af.motion_id = m.id
JOIN c3d_data d ON d.c3d_file_id = cf.id
JOIN markers mk ON mk.id = d.marker_id
WHERE m.name = :motion AND mk.label = :marker
ORDER BY d.frame;
