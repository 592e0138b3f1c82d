// The Reconstruction view's side of the worker: full-body motion from accelerometers on
// both wrists and the lower trunk (+ foot contacts), dissertation ch. 3. A knowledge base
// is built from the skeletal takes of the motions an SQL query selects
// (`skeletalTakesOfQuery`: its motion_id, else id, column), one clip at a time through
// `KnowledgeBaseBuilder` with progress per clip, and stored in the database
// (`knowledge_base`, a derived entity) so it is read back by name. A test motion (left
// out of the base by name when it is in it) gets simulated sensors (`simulateInput`), is
// reconstructed by OLNG and GCCMR over one kd-tree, and comes back as transferred typed
// arrays: frames × joints × 7 poses (forward kinematics) for the ground truth and both
// methods, and the per-frame error.

/** Frames reconstructed between progress messages (and cancellation checks). */
const CHUNK_FRAMES = 25;
/** Most test motions the picker lists. */
const MOTION_LIMIT = 2000;

/** Bases read or built in this worker, by name: {kb, created} (the database keeps the bytes). */
const cache = new Map();

function cancelled(ctx) {
  if (ctx?.isCancelled()) throw new DOMException('the reconstruction was cancelled', 'AbortError');
}

/** The stored bases (without bytes; none in an image without the tables). */
export function bases(db, fewimu) {
  return fewimu.knowledgeBases(db);
}

/** What the view offers: the stored bases, a default query (HDM05's motions, else the
 * source with the most skeletal motions) and the test motions (every motion with a
 * skeletal take). */
export function options(db, fewimu) {
  const motions = fewimu.skeletalMotions(db, MOTION_LIMIT).map((m) => ({ ...m, tbl: m.table }));
  const q = fewimu.defaultBaseQuery(db);
  const walkish = motions.find((m) => m.source === q.name && /walk|jog|sneak/i.test(m.name)) ?? motions.find((m) => m.source === q.name) ?? motions[0];
  return { bases: bases(db, fewimu), defaultQuery: q.sql, defaultName: q.name, motions, defaultMotionId: walkish?.id ?? null };
}

/**
 * Builds a base from the skeletal takes of `query`'s motions and stores it as `name`.
 * Progress: {stage: 'loading', done, total, clip} per take read, then {stage: 'building',
 * done, total} per clip computed (mirrored copies count), then {stage: 'saving'}.
 * Takes whose joint layout differs from the first one's are skipped and listed.
 */
export async function build(db, fewimu, database, { query, name, mirror = false, sites = null }, ctx) {
  if (typeof query !== 'string' || !query.trim()) throw new Error('reconstructionBuild: the motion query is empty');
  const baseName = String(name ?? '').trim();
  if (!baseName) throw new Error('reconstructionBuild: the base needs a name');
  const t0 = performance.now();
  const q = fewimu.skeletalTakesOfQuery(db, query);
  // One take per motion: the first (AMC before BVH).
  const seen = new Set();
  const takes = q.takes.filter((t) => !seen.has(t.motionId) && seen.add(t.motionId));
  if (!takes.length) {
    throw new Error(`the query selects ${q.motionIds.length} motion${q.motionIds.length === 1 ? '' : 's'}, none with a skeletal (AMC or BVH) take: a base needs skeletal motions`);
  }
  const builder = new fewimu.KnowledgeBaseBuilder(Boolean(mirror), sites || undefined);
  const used = [];
  const skipped = [];
  try {
    for (const [i, t] of takes.entries()) {
      cancelled(ctx);
      ctx?.progress({ stage: 'loading', done: i, total: takes.length, clip: t.name });
      let motion;
      try {
        motion = fewimu.loadSkeletalTake(db, t.fileTable, t.fileId);
        // Contact labels from the motion's annotations (the demo image has them), else
        // the base labels the contacts from the kinematics.
        const labels = fewimu.footContactLabels(db, t.motionId, motion.frames);
        builder.add(motion, t.name, t.actor ?? undefined, labels);
        used.push(t);
      } catch (err) {
        skipped.push(`${t.name}: ${err.message}`);
      } finally {
        motion?.free();
      }
    }
    if (!used.length) throw new Error(`no take of the query's ${takes.length} could go into a base:\n${skipped.slice(0, 5).join('\n')}`);
    cancelled(ctx);
    const kb = builder.finish((done, total) => ctx?.progress({ stage: 'building', done, total }));
    const buildMs = performance.now() - t0;
    ctx?.progress({ stage: 'saving' });
    fewimu.ensureKnowledgeBaseTables(db);
    const storedTakes = used.map((t) => ({ motionId: t.motionId, fileTable: t.fileTable, fileId: t.fileId, frames: t.frames }));
    const created = new Date().toISOString();
    fewimu.putKnowledgeBase(db, kb, baseName, query, created, buildMs, storedTakes);
    await database.saveChanges();
    cache.get(baseName)?.kb.free();
    cache.set(baseName, { kb, created });
    return {
      name: baseName,
      frames: kb.frames,
      clips: kb.clipCount,
      mirrored: kb.mirrored,
      buildMs,
      takes: used.length,
      skipped,
      skippedMotions: q.skippedMotionIds.length,
      bases: bases(db, fewimu),
    };
  } finally {
    builder.free();
  }
}

/** Deletes a stored base. */
export async function remove(db, fewimu, database, { name }) {
  const gone = bases(db, fewimu).some((b) => b.name === String(name)) && fewimu.deleteKnowledgeBase(db, String(name));
  if (gone) await database.saveChanges();
  cache.get(name)?.kb.free();
  cache.delete(name);
  return { deleted: gone, bases: bases(db, fewimu) };
}

/** Base `name`, read from the database unless this worker holds the same build (same
 * `created`; another database may hold another base of that name). */
function baseOf(db, fewimu, name) {
  const list = bases(db, fewimu);
  if (!list.length) throw new Error(`there is no knowledge base '${name}': this database has none yet (build one first)`);
  const row = list.find((b) => b.name === name);
  const held = cache.get(name);
  if (held && row && held.created === row.created) return held.kb;
  held?.kb.free();
  cache.delete(name);
  const kb = fewimu.loadKnowledgeBase(db, name);
  cache.set(name, { kb, created: row?.created });
  return kb;
}

/**
 * Reconstructs test motion `motionId` from base `base` with `setup` (A–H) by the
 * `methods` (default both), inputs simulated (`noise`: the Xsens MTx's), contacts
 * `annotated` (the motion's kinematics) or `estimated` (the trunk sensor's gait
 * detector). Returns metadata plus typed arrays, listed in `buffers` to transfer.
 */
export function run(db, fewimu, { base, motionId, setup = 'E', methods = ['olng', 'gccmr'], noise = false, contacts = 'annotated', options = {} }, ctx) {
  const kbAll = baseOf(db, fewimu, String(base));
  const meta = fewimu.motionDetail(db, motionId);
  const take = meta.skeletal;
  if (!take) throw new Error(`motion ${motionId} (${meta.name}) has no skeletal take to reconstruct`);
  const free = [];
  try {
    const motion = fewimu.loadSkeletalTake(db, take.table, take.fileId);
    free.push(motion);
    const leftOut = kbAll.has(meta.name);
    const kb = leftOut ? kbAll.without([meta.name]) : kbAll;
    if (leftOut) free.push(kb);
    ctx?.progress({ stage: 'input' });
    // A base built with a site map places the test motion's sensors by it too.
    const sites = kb.sites;
    const input = fewimu.simulateInput(motion, setup, Boolean(noise), undefined, sites);
    free.push(input);
    const frames = input.frames;
    const acc = input.acc;
    let contactStates = input.contactsReliable;
    let contactsNote = null;
    if (contacts === 'estimated') {
      const est = fewimu.estimateContacts(motion, frames, sites);
      contactStates = est.contacts;
      contactsNote = est.reason;
    }
    const truthMotion = input.truthMotion();
    free.push(truthMotion);
    const truthFk = truthMotion.forwardKinematics();
    ctx?.progress({ stage: 'kd-tree', frames: kb.frames });
    const first = new fewimu.Reconstruction(kb, setup, methods[0] ?? 'gccmr', options);
    free.push(first);
    const out = {
      name: meta.name,
      motionId,
      base: String(base),
      baseFrames: kb.frames,
      leftOut,
      setup: first.setup,
      k: first.k,
      kdBuildMs: first.kdBuildMs,
      frames,
      rateHz: input.rateHz,
      names: truthMotion.names,
      parents: Int32Array.from(truthMotion.parents),
      truth: { fk: truthFk },
      contacts: contactStates,
      contactsNote,
      noise: Boolean(noise),
      methods: {},
    };
    const buffers = [truthFk.buffer, contactStates.buffer];
    const d = acc.length / frames;
    for (const method of methods) {
      const r = first.forMotion(motion, method);
      free.push(r);
      const poses = new Float32Array(frames * r.frameLength);
      for (let f = 0; f < frames; f += CHUNK_FRAMES) {
        cancelled(ctx);
        ctx?.progress({ stage: 'reconstructing', method, done: f, total: frames });
        const g = Math.min(frames, f + CHUNK_FRAMES);
        poses.set(r.reconstructMotion(acc.subarray(f * d, g * d), contactStates.subarray(2 * f, 2 * g)), f * r.frameLength);
      }
      const err = input.error(poses);
      const m = input.motionOf(poses);
      const fk = m.forwardKinematics();
      m.free();
      const times = r.stageTimes();
      out.methods[method] = { fk, errorCm: err.perFrameCm, rmsCm: err.rmsCm, times, fallbacks: r.fallbacks };
      buffers.push(fk.buffer, err.perFrameCm.buffer);
    }
    return { result: out, buffers };
  } finally {
    for (const o of free.reverse()) o.free();
  }
}
