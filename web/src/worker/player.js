// The motion player's side of the worker: search the database for motions (actor, event
// with its keyword hierarchy, source, motion number), and load motions for playback —
// the skeletal take through the Rust forward kinematics (`loadSkeletalTake` →
// `forwardKinematics`, frames × joints × 7), marker takes as frames × markers × 3 in the
// viewer's y-up frame, IMU placements and the annotation segments. Everything returned
// is flat typed arrays plus small metadata objects; the buffers are transferred.
import { runSql } from './sql.js';

/** Most motions one search lists; more are counted and the form says so. */
export const SEARCH_LIMIT = 500;
/** Most motions one load (or one query sent to the player) takes. */
export const LOAD_LIMIT = 12;

function rows(db, sql, params = []) {
  const st = runSql(db, sql, { params, maxRows: 1_000_000 }).statements[0];
  return st.rows.map((r) => Object.fromEntries(st.columns.map((c, i) => [c, r[i]])));
}

/**
 * The number in a take's name: HDM05 `HDM_bd_throwBasketball_001_120` → 1 and
 * `HDM_dg_06-03_03_120` → 3 (the last number is the frame rate), CMU `02_01` → 1, the
 * dogs' `D1_001_KAN01_001` → 1; null when the name has none.
 * @param {string} name
 */
export function motionNumber(name) {
  const m = /^HDM_[a-z]{2}_.+_(\d+)_\d+$/.exec(name) ?? /^\d+_(\d+)$/.exec(name) ?? /_(\d+)$/.exec(name);
  return m ? Number(m[1]) : null;
}

/** What the search form offers: actors (human and animal), keywords with parents, sources. */
export function searchOptions(db) {
  const actors = rows(db, "SELECT name, 'human' AS kind FROM actors UNION ALL SELECT name, 'animal' FROM animal ORDER BY 1").map((r) => r.name);
  const keywords = rows(
    db,
    `SELECT k.keyword, p.keyword AS parent, (SELECT count(DISTINCT motion_id) FROM annotations a WHERE a.keyword_id = k.id) AS motions
       FROM keywords k LEFT JOIN keywords p ON p.id = k.parent_id ORDER BY k.keyword`,
  );
  const sources = rows(db, 'SELECT DISTINCT source FROM motion WHERE source IS NOT NULL ORDER BY source').map((r) => r.source);
  return { actors, keywords, sources };
}

/**
 * Motions matching every given criterion: `actor` (a human actor or an animal, by name),
 * `event` (a keyword; motions annotated with it or any keyword below it), `source`, and
 * `number` (the take number of the name, see motionNumber).
 * @param {any} db
 * @param {{actor?: string, event?: string, source?: string, number?: number|string}} q
 */
export function searchMotions(db, { actor, event, source, number } = {}) {
  const clean = (v) => (typeof v === 'string' && v.trim() ? v.trim() : null);
  actor = clean(actor);
  event = clean(event);
  source = clean(source);
  const wanted = number === undefined || number === null || number === '' ? null : Number(number);
  if (wanted !== null && !(Number.isInteger(wanted) && wanted >= 0)) throw new Error(`motion number must be a whole number ≥ 0, got '${number}'`);
  if (event && !rows(db, 'SELECT 1 FROM keywords WHERE keyword = ?', [event]).length) {
    throw new Error(`no keyword '${event}' in this database (the event list shows the keywords it has)`);
  }
  const found = rows(
    db,
    `WITH RECURSIVE below(id) AS (
        SELECT id FROM keywords WHERE keyword = :event
        UNION SELECT k.id FROM keywords k JOIN below b ON k.parent_id = b.id)
     SELECT m.id, m.name, m.source, m.file_type, m.synthesized,
       (SELECT group_concat(name, ', ') FROM (
          SELECT a.name FROM actors_motion am JOIN actors a ON a.id = am.actor_id WHERE am.motion_id = m.id
          UNION SELECT an.name FROM animal_motion x JOIN animal an ON an.id = x.animal_id WHERE x.motion_id = m.id)) AS actors,
       (SELECT group_concat(keyword, ', ') FROM (
          SELECT DISTINCT k.keyword FROM annotations n JOIN keywords k ON k.id = n.keyword_id WHERE n.motion_id = m.id)) AS keywords,
       (SELECT group_concat(t, ' ') FROM (
          SELECT 'amc' AS t FROM amc_file WHERE motion_id = m.id UNION SELECT 'bvh' FROM bvh_file WHERE motion_id = m.id
          UNION SELECT 'c3d' FROM c3d_file WHERE motion_id = m.id UNION SELECT 'trc' FROM trc_file WHERE motion_id = m.id
          UNION SELECT 'imu' FROM imu_file WHERE motion_id = m.id UNION SELECT 'xsens' FROM xsens_file WHERE motion_id = m.id)) AS takes,
       COALESCE((SELECT frame_count || ' @ ' || frame_rate FROM amc_file WHERE motion_id = m.id LIMIT 1),
                (SELECT frame_count || ' @ ' || frame_rate FROM bvh_file WHERE motion_id = m.id LIMIT 1),
                (SELECT frame_count || ' @ ' || frame_rate FROM c3d_file WHERE motion_id = m.id LIMIT 1),
                (SELECT frame_count || ' @ ' || frame_rate FROM trc_file WHERE motion_id = m.id LIMIT 1)) AS frames_at_hz
     FROM motion m
     WHERE (:actor IS NULL
            OR EXISTS (SELECT 1 FROM actors_motion am JOIN actors a ON a.id = am.actor_id WHERE am.motion_id = m.id AND a.name = :actor)
            OR EXISTS (SELECT 1 FROM animal_motion x JOIN animal an ON an.id = x.animal_id WHERE x.motion_id = m.id AND an.name = :actor))
       AND (:event IS NULL OR EXISTS (SELECT 1 FROM annotations n WHERE n.motion_id = m.id AND n.keyword_id IN (SELECT id FROM below)))
       AND (:source IS NULL OR m.source = :source)
     ORDER BY m.name, m.id`,
    { ':actor': actor, ':event': event, ':source': source },
  );
  const withNumber = found.map((m) => ({ ...m, number: motionNumber(m.name), playable: /amc|bvh|c3d|trc/.test(m.takes ?? '') }));
  const matching = wanted === null ? withNumber : withNumber.filter((m) => m.number === wanted);
  return { motions: matching.slice(0, SEARCH_LIMIT), total: matching.length, limit: SEARCH_LIMIT };
}

const SKELETAL_TABLES = ['amc_file', 'bvh_file'];
const MARKER_TABLES = ['c3d_file', 'trc_file'];

/** A motion's first take among `tables` (`{tbl, id, frame_rate, sync_frame, path}`), or undefined. */
function firstTake(db, motionId, tables) {
  const sql = tables.map((t) => `SELECT '${t}' AS tbl, id, frame_rate, sync_frame, path FROM ${t} WHERE motion_id = ?1`).join(' UNION ALL ');
  return rows(db, `${sql} LIMIT 1`, [motionId])[0];
}

/** Distinct motion ids of a query's result (its `motion_id` column, else `id`), in order. */
export function motionIdsOf(db, { sql, params }) {
  const st = runSql(db, sql, { params, maxRows: 1_000_000 }).statements.find((s) => s.columns.length);
  if (!st) throw new Error('the query returns no rows to play');
  let col = st.columns.indexOf('motion_id');
  if (col < 0) col = st.columns.indexOf('id');
  if (col < 0) throw new Error(`the result has no motion_id column (columns: ${st.columns.join(', ')})`);
  const ids = [...new Set(st.rows.map((r) => r[col]).filter((v) => Number.isInteger(v)))];
  if (!ids.length) throw new Error('the result holds no motion ids');
  const known = new Set(rows(db, `SELECT id FROM motion WHERE id IN (${ids.map(() => '?').join(',')})`, ids).map((r) => r.id));
  const unknown = ids.filter((id) => !known.has(id));
  if (unknown.length) throw new Error(`motion_id ${unknown.slice(0, 5).join(', ')} ${unknown.length === 1 ? 'is' : 'are'} not in table motion`);
  return { ids: ids.slice(0, LOAD_LIMIT), total: ids.length, limit: LOAD_LIMIT };
}

/**
 * Marker coordinates in the viewer's frame (y up, metres). C3D labs are z up; the
 * rotation (x, y, z) → (y, z, x) makes z the viewer's up and is the one that puts a
 * Vicon C3D onto the ASF/AMC of the same take (HDM05's paired take lines up within
 * centimetres; the plain (x, z, −y) turn would leave the two 90° apart about the
 * vertical). A rotation, never a mirror: left stays left.
 */
function toYUp(data, zUp) {
  if (!zUp) return data;
  for (let i = 0; i < data.length; i += 3) {
    const x = data[i];
    data[i] = data[i + 1];
    data[i + 1] = data[i + 2];
    data[i + 2] = x;
  }
  return data;
}

/**
 * Loads motions for the player.
 * @param {any} db sql.js database
 * @param {any} fewimu the wasm module
 * @param {{motionIds: number[]}} payload
 * @returns {{motions: object[], buffers: ArrayBuffer[]}}
 */
export function loadMotions(db, fewimu, { motionIds }) {
  if (!Array.isArray(motionIds) || !motionIds.length) throw new Error('loadMotions: no motion ids given');
  if (motionIds.length > LOAD_LIMIT) throw new Error(`loadMotions: at most ${LOAD_LIMIT} motions at once, ${motionIds.length} asked for`);
  const motions = [];
  const buffers = [];
  for (const id of motionIds) {
    const [meta] = rows(db, 'SELECT id, name, source, file_type FROM motion WHERE id = ?', [id]);
    if (!meta) throw new Error(`motion ${id} is not in the database`);
    const entry = { id, name: meta.name, source: meta.source, fileType: meta.file_type };
    entry.actors = rows(
      db,
      `SELECT a.name FROM actors_motion am JOIN actors a ON a.id = am.actor_id WHERE am.motion_id = ?
       UNION SELECT an.name FROM animal_motion x JOIN animal an ON an.id = x.animal_id WHERE x.motion_id = ?`,
      [id, id],
    ).map((r) => r.name);

    const skel = firstTake(db, id, SKELETAL_TABLES);
    if (skel) {
      let motion;
      try {
        motion = fewimu.loadSkeletalTake(db, skel.tbl, skel.id);
        const fk = motion.forwardKinematics();
        entry.skeleton = {
          table: skel.tbl,
          fileId: skel.id,
          path: skel.path,
          names: motion.names,
          parents: Int32Array.from(motion.parents),
          frames: motion.frames,
          rateHz: motion.rateHz,
          syncFrame: skel.sync_frame ?? 0,
          fk,
        };
        buffers.push(fk.buffer);
      } catch (err) {
        throw new Error(`motion ${id} (${meta.name}): ${err.message}`);
      } finally {
        motion?.free();
      }
    }

    const mk = firstTake(db, id, MARKER_TABLES);
    if (mk) {
      let frames;
      try {
        frames = fewimu.loadFrames(db, mk.tbl, mk.id);
        const channels = frames.channels;
        const labels = [];
        for (let c = 0; c < channels.length; c += 3) labels.push(channels[c].replace(/\.x_m$/, ''));
        const positions = toYUp(frames.data, mk.tbl === 'c3d_file');
        // The C3D's events (foot strike, foot off, …) go on the annotation track.
        entry.events = mk.tbl === 'c3d_file' ? rows(db, 'SELECT label, context, time_s AS timeS, frame FROM c3d_event WHERE file_id = ? ORDER BY time_s', [mk.id]) : [];
        entry.markers = { table: mk.tbl, fileId: mk.id, path: mk.path, labels, positions, frames: frames.frameCount, rateHz: mk.frame_rate, syncFrame: mk.sync_frame ?? 0, upAxis: mk.tbl === 'c3d_file' ? 'z' : 'y' };
        buffers.push(positions.buffer);
      } catch (err) {
        throw new Error(`motion ${id} (${meta.name}): markers: ${err.message}`);
      } finally {
        frames?.free();
      }
    }

    // Where the motion's inertial sensors sat: imu_data.joint_id, xsens name_map.
    entry.imus = rows(
      db,
      `SELECT DISTINCT j.name AS joint, COALESCE(s.description, s.device || ' ' || COALESCE(s.serial, s.id)) AS label
         FROM imu_file f JOIN imu_data d ON d.file_id = f.id AND d.frame = 0
         JOIN joints j ON j.id = d.joint_id JOIN imu_sensor s ON s.id = d.sensor_id WHERE f.motion_id = ?1
       UNION SELECT j.name, COALESCE(i.name, 'Xsens ' || i.id) FROM xsens_file f JOIN name_map n ON n.file_id = f.id
         JOIN joints j ON j.id = n.joint_id JOIN xsens_info i ON i.id = n.sensor_id WHERE f.motion_id = ?1`,
      [id],
    );

    entry.annotations = rows(
      db,
      `SELECT k.keyword, n.startframe AS start, n.endframe AS end, n.annotator,
              (SELECT p.keyword FROM keywords p WHERE p.id = k.parent_id) AS parent
         FROM annotations n JOIN keywords k ON k.id = n.keyword_id WHERE n.motion_id = ? ORDER BY n.startframe, k.keyword`,
      [id],
    );
    if (!entry.skeleton && !entry.markers) throw new Error(`motion ${id} (${meta.name}) has no skeletal or marker take to play (takes: ${meta.file_type})`);
    motions.push(entry);
  }
  return { motions, buffers };
}

/** A motion's skeletal take as BVH text. */
export function exportBvh(db, fewimu, { motionId }) {
  const skel = firstTake(db, motionId, SKELETAL_TABLES);
  if (!skel) throw new Error(`motion ${motionId} has no skeletal take to export as BVH`);
  const [meta] = rows(db, 'SELECT name FROM motion WHERE id = ?', [motionId]);
  const motion = fewimu.loadSkeletalTake(db, skel.tbl, skel.id);
  try {
    return { name: `${meta?.name ?? `motion-${motionId}`}.bvh`, text: fewimu.writeBvh(motion) };
  } finally {
    motion.free();
  }
}
