// The motion player's side of the worker: search the database for motions (actor, event
// with its keyword hierarchy, source, motion number), and load motions for playback —
// the skeletal take through the Rust forward kinematics (`loadSkeletalTake` →
// `forwardKinematics`, frames × joints × 7), marker takes as frames × markers × 3 in the
// viewer's y-up frame, IMU placements and the annotation segments. Everything returned
// is flat typed arrays plus small metadata objects; the buffers are transferred.
import { runSql } from './sql.js';

/** Most motions one load (or one query sent to the player) takes. */
export const LOAD_LIMIT = 12;

/** What the search form offers: actors (human and animal), keywords with parents, sources. */
export function searchOptions(db, fewimu) {
  return fewimu.searchOptions(db);
}

/**
 * Motions matching every given criterion (the core's `search_motions`): `actor` (a human
 * actor or an animal, by name), `event` (a keyword; motions annotated with it or any
 * keyword below it), `source`, and `number` (the take number of the name).
 * @param {{actor?: string, event?: string, source?: string, number?: number|string}} q
 */
export function searchMotions(db, fewimu, { actor, event, source, number } = {}) {
  const given = number === undefined || number === null || String(number).trim() === '';
  const wanted = given ? undefined : Number(number);
  if (!given && !(Number.isInteger(wanted) && wanted >= 0)) throw new Error(`motion number must be a whole number ≥ 0, got '${number}'`);
  const text = (v) => (typeof v === 'string' && v.trim() ? v.trim() : undefined);
  return fewimu.searchMotions(db, text(actor), text(event), text(source), wanted);
}

/** Distinct motion ids of a query's result (its `motion_id` column, else `id`), in order. */
export function motionIdsOf(db, fewimu, { sql, params }) {
  const st = runSql(db, sql, { params, maxRows: 1_000_000 }).statements.find((s) => s.columns.length);
  if (!st) throw new Error('the query returns no rows to play');
  let col = st.columns.indexOf('motion_id');
  if (col < 0) col = st.columns.indexOf('id');
  if (col < 0) throw new Error(`the result has no motion_id column (columns: ${st.columns.join(', ')})`);
  const ids = [...new Set(st.rows.map((r) => r[col]).filter((v) => Number.isInteger(v)))];
  if (!ids.length) throw new Error('the result holds no motion ids');
  const unknown = Array.from(fewimu.missingMotions(db, Float64Array.from(ids)));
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
    const d = fewimu.motionDetail(db, id);
    const entry = { id, name: d.name, source: d.source, fileType: d.fileType, actors: d.actors };
    const skel = d.skeletal;
    if (skel) {
      let motion;
      try {
        motion = fewimu.loadSkeletalTake(db, skel.table, skel.fileId);
        const fk = motion.forwardKinematics();
        entry.skeleton = {
          table: skel.table,
          fileId: skel.fileId,
          path: skel.path,
          names: motion.names,
          parents: Int32Array.from(motion.parents),
          frames: motion.frames,
          rateHz: motion.rateHz,
          syncFrame: skel.syncFrame,
          fk,
        };
        buffers.push(fk.buffer);
      } catch (err) {
        throw new Error(`motion ${id} (${d.name}): ${err.message}`);
      } finally {
        motion?.free();
      }
    }
    const mk = d.markers;
    if (mk) {
      let frames;
      try {
        frames = fewimu.loadFrames(db, mk.table, mk.fileId);
        const channels = frames.channels;
        const labels = [];
        for (let c = 0; c < channels.length; c += 3) labels.push(channels[c].replace(/\.x$/, ''));
        const positions = toYUp(frames.data, mk.table === 'c3d_file');
        // The C3D's events (foot strike, foot off, …) go on the annotation track.
        entry.events = d.events;
        entry.markers = { table: mk.table, fileId: mk.fileId, path: mk.path, labels, positions, frames: frames.frameCount, rateHz: mk.rateHz, syncFrame: mk.syncFrame, upAxis: mk.table === 'c3d_file' ? 'z' : 'y' };
        buffers.push(positions.buffer);
      } catch (err) {
        throw new Error(`motion ${id} (${d.name}): markers: ${err.message}`);
      } finally {
        frames?.free();
      }
    }
    // Where the motion's inertial sensors sat (imu_data.joint_id, xsens name_map), and
    // its annotation segments.
    entry.imus = d.imus;
    entry.annotations = d.annotations;
    if (!entry.skeleton && !entry.markers) throw new Error(`motion ${id} (${d.name}) has no skeletal or marker take to play (takes: ${d.fileType})`);
    motions.push(entry);
  }
  return { motions, buffers };
}

/** A motion's skeletal take as BVH text. */
export function exportBvh(db, fewimu, { motionId }) {
  const d = fewimu.motionDetail(db, motionId);
  if (!d.skeletal) throw new Error(`motion ${motionId} has no skeletal take to export as BVH`);
  const motion = fewimu.loadSkeletalTake(db, d.skeletal.table, d.skeletal.fileId);
  try {
    return { name: `${d.name}.bvh`, text: fewimu.writeBvh(motion) };
  } finally {
    motion.free();
  }
}
