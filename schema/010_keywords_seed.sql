-- The top of the keyword hierarchy: the motion classes of the HDM05 documentation
-- (Müller et al. 2007, §3) under which annotations are filed. Importers add finer
-- keywords below these.
INSERT OR IGNORE INTO keywords (id, keyword, parent_id) VALUES
    (1, 'locomotion', NULL),
    (2, 'walk', 1),
    (3, 'run', 1),
    (4, 'hop', 1),
    (5, 'jump', 1),
    (6, 'sports', NULL),
    (7, 'basketball', 6),
    (8, 'dancing', 6),
    (9, 'kick', 6),
    (10, 'throw', 6),
    (11, 'grabbing/depositing', NULL),
    (12, 'sitting/lying', NULL),
    (13, 'miscellaneous', NULL),
    (14, 'walk sideways', 2),
    (15, 'walk backwards', 2);
