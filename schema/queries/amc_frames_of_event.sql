-- title: AMC frames of an event by actor and source (frame blobs)
-- description: The takes of amc_data_of_event as one frame blob each (frames × channels float32, channel names in `channels`): the same numbers in one row per take instead of one per frame and joint, for loading into a Float32Array.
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
SELECT f.motion_id, f.id AS file_id, b.frame_count, b.channel_count, b.channels, b.data
FROM takes t
JOIN amc_file f ON f.motion_id = t.id
JOIN frame_blob b ON b.file_table = 'amc_file' AND b.file_id = f.id
ORDER BY f.id;
