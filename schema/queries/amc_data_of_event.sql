-- title: AMC data of an event by actor and source
-- description: Every AMC frame of the takes of one actor and collection annotated with an event or a finer keyword (dissertation §2.1.4, query 6, there `throwing`, `mm`, `HDM05`; `mm` is not in the shared data).
-- schema: human
-- param: event text = throw
-- param: actor text = bd
-- param: source text = HDM05
WITH RECURSIVE under (id, depth) AS (
    SELECT id, 0 FROM keywords WHERE keyword = :event
    UNION ALL
    SELECT k.id, u.depth + 1 FROM keywords k JOIN under u ON k.parent_id = u.id WHERE u.depth < 64
),
takes AS (
    SELECT DISTINCT m.id
    FROM motion m
    JOIN annotations an ON an.motion_id = m.id
    JOIN under u ON u.id = an.keyword_id
    JOIN actors_motion am ON am.motion_id = m.id
    JOIN actors a ON a.id = am.actors_id
    WHERE a.name = :actor AND m.source = :source
)
SELECT f.motion_id, d.amc_file_id, d.frame, j.name AS joint, d.tx, d.ty, d.tz, d.rx, d.ry, d.rz
FROM takes t
JOIN amc_file f ON f.motion_id = t.id
JOIN amc_data d ON d.amc_file_id = f.id
JOIN joints j ON j.id = d.joint_id
ORDER BY d.amc_file_id, d.frame, d.joint_id;
