-- title: All actors
-- description: Every human subject with the facts the collections give (dissertation §2.1.4, query 1).
-- schema: human
SELECT a.id, a.name, a.gender, a.height_cm, a.age_years,
       (SELECT count(*) FROM actors_motion am WHERE am.actors_id = a.id) AS motions
FROM actors a
ORDER BY a.name;
