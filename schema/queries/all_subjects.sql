-- title: All subjects (quadruped)
-- description: Every animal with its type and facts (dissertation §2.2.3, query 1).
-- schema: quadruped
SELECT an.id, an.name, t.name AS type, an.sex, an.age_years, an.height_cm, an.weight_kg,
       (SELECT count(*) FROM animal_motion am WHERE am.animal_id = an.id) AS motions
FROM animal an
JOIN animal_type t ON t.id = an.type_id
ORDER BY an.name;
