-- title: Subjects of a type (quadruped)
-- description: The animals of one type (dissertation §2.2.3, query 2, there `sheep`; the shared data has dogs).
-- schema: quadruped
-- param: type text = dog
SELECT an.id, an.name, an.sex, an.age_years, an.height_cm, an.weight_kg
FROM animal an
JOIN animal_type t ON t.id = an.type_id
WHERE t.name = :type
ORDER BY an.name;
