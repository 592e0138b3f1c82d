-- title: TRC data of a gait by an animal for a marker (quadruped)
-- description: One marker's trajectory in every TRC take of an animal annotated with a gait (dissertation §2.2.3, query 5, there `trot`, `Gaia`, `ShoulderR`).
-- schema: quadruped
-- param: gait text = trot
-- param: animal text = Gaia
-- param: marker text = ShoulderR
SELECT m.name AS motion, d.frame, d.x, d.y, d.z
FROM animal an
JOIN animal_motion am ON am.animal_id = an.id
JOIN motion m ON m.id = am.motion_id
JOIN annotations a ON a.motion_id = m.id
JOIN keywords k ON k.id = a.keyword_id
JOIN trc_file f ON f.motion_id = m.id
JOIN trc_data d ON d.trc_file_id = f.id
JOIN markers mk ON mk.id = d.marker_id
WHERE k.keyword = :gait AND an.name = :animal AND mk.label = :marker
ORDER BY m.id, d.frame;
