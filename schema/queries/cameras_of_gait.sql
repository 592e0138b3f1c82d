-- title: Cameras used for a gait (quadruped)
-- description: The video cameras that filmed motions annotated with a gait (dissertation §2.2.3, query 4, there `canter`).
-- schema: quadruped
-- param: gait text = canter
SELECT DISTINCT c.id, c.name, c.resolution, c.frame_rate
FROM camera c
JOIN motion_camera mc ON mc.c_id = c.id
JOIN annotations a ON a.motion_id = mc.m_id
JOIN keywords k ON k.id = a.keyword_id
WHERE k.keyword = :gait
ORDER BY c.id;
