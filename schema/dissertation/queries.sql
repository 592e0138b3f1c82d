-- The example queries of the dissertation, §2.1.4.2 (human) and §2.2.3.2 (quadruped), in
-- its style (comma joins, literal values) and on its attribute names. The dissertation's
-- printed text is not in this repository; these are written from its descriptions of the
-- queries and the fragments quoted in the project's issues (`select * from c3d_data where
-- c3d_file_id=1 …`, `sync_frame` × `frame_rate`), so they run as a reader of the
-- dissertation would type them. `crates/motiondb/tests/migrate.rs` runs every one of them
-- on SQLite (a fresh and a migrated image), the wasm tests on sql.js and the import test
-- on PostgreSQL. The saved queries of schema/queries/ are the app's versions of the same
-- questions (keywords with everything below them, parameters).
--
-- Each query starts with a line `-- query:` then its id and title, and ends with `;`.

-- query: human-1 All actors
select * from actors;

-- query: human-2 All keywords with their parent
select * from keywords;

-- query: human-3 Annotations of the event group `sports` (the keywords one level below it)
select * from annotations
where keyword_id in (select id from keywords
                     where parent_id = (select id from keywords where keyword = 'sports'));

-- query: human-4 Motions annotated with `dancing`
select distinct m.id from motion m, annotations an, keywords k
where an.motion_id = m.id and an.keyword_id = k.id and k.keyword = 'dancing';

-- query: human-5 C3D data of file 1 from its synchronisation point on
select * from c3d_data
where c3d_file_id = 1
  and frame >= (select sync_frame * frame_rate from c3d_file where id = 1);

-- query: human-6 AMC data of `throwing` motions of actor `mm` from HDM05
select ad.* from amc_data ad, amc_file af, motion m, actors_motion am, actors a,
                 annotations an, keywords k
where ad.amc_file_id = af.id and af.motion_id = m.id
  and am.motion_id = m.id and am.actors_id = a.id
  and an.motion_id = m.id and an.keyword_id = k.id
  and k.keyword = 'throwing' and a.name = 'mm' and m.source = 'HDM05';

-- query: extra-1 Xsens orientation and acceleration of one file (not one of the 11: the Table 2.3 names)
select frame, sensor_id, sens_ornt_w, sens_ornt_x, sens_ornt_y, sens_ornt_z,
       sens_acc_x, sens_acc_y, sens_acc_z
from xsens_data where xsens_file_id = 1;

-- query: quadruped-1 All subjects
select * from animal;

-- query: quadruped-2 Subjects of the type `sheep`
select a.* from animal a, animal_type t where a.type_id = t.id and t.name = 'sheep';

-- query: quadruped-3 Motions annotated with `canter` or `gallop`
select distinct m.* from motion m, annotations an, keywords k
where an.motion_id = m.id and an.keyword_id = k.id
  and (k.keyword = 'canter' or k.keyword = 'gallop');

-- query: quadruped-4 Cameras that filmed a `canter`
select distinct c.* from camera c, motion_camera mc, annotations an, keywords k
where mc.c_id = c.id and mc.m_id = an.motion_id and an.keyword_id = k.id
  and k.keyword = 'canter';

-- query: quadruped-5 TRC data of marker `ShoulderR` of `Gaia` trotting
select td.* from trc_data td, trc_file tf, motion m, animal_motion am, animal a,
                 annotations an, keywords k, markers mk
where td.trc_file_id = tf.id and tf.motion_id = m.id
  and am.motion_id = m.id and am.animal_id = a.id
  and an.motion_id = m.id and an.keyword_id = k.id
  and td.marker_id = mk.id
  and k.keyword = 'trot' and a.name = 'Gaia' and mk.label = 'ShoulderR';
