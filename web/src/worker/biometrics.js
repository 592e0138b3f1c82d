// The Biometrics view's side of the worker: gender, height and age from single walking
// steps of one IMU (dissertation ch. 4). A recording comes from a file (any IMU text the
// Rust readers know, through `readImu` → `sixAxesOfImu`, gaps filled) or from the open
// database (`xsens_data` / `imu_data` rows → `sixAxes`). The training set is every
// database recording of one sensor placement and rate whose actor has a gender, height
// or age (`actors` through `actors_motion`): segmented, its steps' 56 features computed
// and kept here per placement and rate, so training, leaving a subject out and
// evaluating do not read the rows again. The model lives here (one at a time); the page
// gets its summary, and its bytes only when it asks to save it.

import { withImu } from './imu-source.js';
import { envelope } from './envelope.js';

export const PLACEMENT_NAMES = { lb: 'lower back', lf: 'left foot', rf: 'right foot' };
/** Most points of the signal plot; longer recordings become a min/max envelope. */
export const MAX_SIGNAL_POINTS = 200_000;

/** The placement a file's name gives (`…_lb.txt` → `lb`), by the core's site rule. */
export function placementOf(fewimu, name) {
  const site = fewimu.siteOfName(String(name ?? ''));
  return fewimu.sites().find((s) => s.key === site)?.placement ?? null;
}

/** Every IMU recording of the database (the core's `imuFiles`) with its placement and
 * its one actor's demographics: `{table, id, motionId, motion, path, sensor, joint,
 * placement, frames, rateHz, gyroscope, actor: {id, name, gender, heightCm, ageYears} |
 * null}`. */
export function sources(db, fewimu) {
  const order = (f) => `${f.table}\u0000${f.shortPath}`;
  return fewimu.imuFiles(db).sort((a, b) => (order(a) < order(b) ? -1 : order(a) > order(b) ? 1 : 0)).map((f) => ({
    table: f.table, id: f.id, motionId: f.motionId, motion: f.motion, path: f.shortPath, sensor: f.sensor, joint: f.joint ?? '',
    placement: f.placement, frames: f.frameCount, rateHz: f.rateInHz, gyroscope: f.gyroscope, actor: f.actor,
  }));
}

const hasDemographics = (a) => a && (a.gender !== null || a.heightCm !== null || a.ageYears !== null);

/** A recording's six axes (a database file or a file's bytes, read the same way; gaps
 * filled) with its name, format, path, warnings and missing samples. */
function axesOf(db, fewimu, source) {
  const got = withImu(db, fewimu, source, (rec) => fewimu.sixAxesOfImu(rec));
  return got && { ...got.value, name: got.name, format: got.format, path: got.path, warnings: got.warnings, missing: got.missing };
}

// ---- the training set, per database, placement and rate

/** db → Map(key → set); a set is dropped when the database's recordings change. */
const sets = new WeakMap();

/** What the training sets depend on: the recordings, their lengths and their actors. */
function dbStamp(list) {
  return JSON.stringify(list.map((s) => [s.table, s.id, s.frames, s.actor]));
}

/** The rate most of a placement's labelled recordings have. */
function usualRate(list, placement) {
  const counts = new Map();
  for (const s of list) if (s.placement === placement && s.gyroscope && hasDemographics(s.actor)) counts.set(s.rateHz, (counts.get(s.rateHz) ?? 0) + 1);
  return [...counts].sort((a, b) => b[1] - a[1])[0]?.[0] ?? null;
}

/**
 * The steps of every labelled recording of `placement` at `rateHz`: `{placement, rateHz,
 * features: Float64Array (rows × 56), gait: Float64Array (rows × gaitWidth, the gait
 * features), gaitWidth, subject: Uint32Array, actors: [{id, name, gender,
 * heightCm, ageYears, steps, recordings}], recordings: [{table, id, path, actorId, steps}],
 * skipped: [reason]}`. Computed once, then kept.
 */
export function trainingSet(db, fewimu, { placement, rateHz }, ctx) {
  if (!db) throw new Error('the training set comes from the open database, and none is open');
  const list = sources(db, fewimu);
  const stamp = dbStamp(list);
  let byKey = sets.get(db);
  if (!byKey || byKey.stamp !== stamp) {
    byKey = new Map();
    byKey.stamp = stamp;
    sets.set(db, byKey);
  }
  rateHz ??= usualRate(list, placement);
  const key = `${placement}@${rateHz}`;
  if (byKey.has(key)) return byKey.get(key);
  const candidates = list.filter((s) => s.placement === placement && hasDemographics(s.actor));
  const skipped = [];
  const use = [];
  for (const s of candidates) {
    if (!s.gyroscope) skipped.push(`${s.path}: no gyroscope`);
    else if (s.rateHz !== rateHz) skipped.push(`${s.path}: ${s.rateHz} Hz, not ${rateHz} Hz`);
    else use.push(s);
  }
  if (!use.length) {
    throw new Error(`the open database has no ${PLACEMENT_NAMES[placement] ?? placement} recording${rateHz ? ` at ${rateHz} Hz` : ''} with a gyroscope whose actor has a gender, height or age (actors table): nothing to train on`);
  }
  const actors = [];
  const actorIndex = new Map();
  const recordings = [];
  const parts = [];
  const gaitParts = [];
  const subjects = [];
  let rowsTotal = 0;
  use.forEach((s, k) => {
    ctx?.progress?.({ stage: 'features', done: k, total: use.length, path: s.path });
    let axes;
    try {
      axes = axesOf(db, fewimu, { kind: 'db', table: s.table, id: s.id, path: s.path });
      const seg = fewimu.segmentSteps(axes.rateHz, axes.acc, axes.gyr, placement);
      const f = fewimu.stepFeatures(axes.rateHz, axes.acc, axes.gyr, seg.steps);
      const g = fewimu.gaitFeatures(axes.rateHz, axes.acc, axes.gyr, seg.steps, seg.stepPeriodS);
      if (!actorIndex.has(s.actor.id)) {
        actorIndex.set(s.actor.id, actors.length);
        actors.push({ ...s.actor, steps: 0, recordings: 0 });
      }
      const index = actorIndex.get(s.actor.id);
      const steps = f.length / 56;
      actors[index].steps += steps;
      actors[index].recordings++;
      parts.push(f);
      gaitParts.push(g);
      subjects.push({ index, steps });
      rowsTotal += steps;
      recordings.push({ table: s.table, id: s.id, path: s.path, actorId: s.actor.id, steps });
    } catch (err) {
      skipped.push(`${s.path}: ${err.message}`);
    }
  });
  if (!rowsTotal) throw new Error(`no steps were found in the ${use.length} labelled recordings: ${skipped.join('; ')}`);
  const G = fewimu.gaitFeatureNames().length;
  const features = new Float64Array(rowsTotal * 56);
  const gait = new Float64Array(rowsTotal * G);
  const subject = new Uint32Array(rowsTotal);
  let at = 0;
  parts.forEach((f, k) => {
    features.set(f, at * 56);
    gait.set(gaitParts[k], at * G);
    subject.fill(subjects[k].index, at, at + subjects[k].steps);
    at += subjects[k].steps;
  });
  const set = { placement, rateHz, features, gait, gaitWidth: G, subject, actors, recordings, skipped };
  byKey.set(key, set);
  return set;
}

/** The demographics arrays of a set's actors, as the exports take them. */
function demographics(actors) {
  return {
    gender: Int8Array.from(actors, (a) => (a.gender === 'F' ? 0 : a.gender === 'M' ? 1 : -1)),
    heightCm: Float64Array.from(actors, (a) => a.heightCm ?? NaN),
    ageYears: Float64Array.from(actors, (a) => a.ageYears ?? NaN),
  };
}

/** The set's rows without one actor's (leave this subject out). */
function withoutActor(set, actorId) {
  const leave = set.actors.findIndex((a) => a.id === actorId);
  if (leave < 0) return { features: set.features, gait: set.gait, subject: set.subject, left: null };
  let n = 0;
  for (const s of set.subject) if (s !== leave) n++;
  const G = set.gaitWidth;
  const features = new Float64Array(n * 56);
  const gait = new Float64Array(n * G);
  const subject = new Uint32Array(n);
  let j = 0;
  set.subject.forEach((s, i) => {
    if (s === leave) return;
    features.set(set.features.subarray(i * 56, (i + 1) * 56), j * 56);
    gait.set(set.gait.subarray(i * G, (i + 1) * G), j * G);
    subject[j++] = s;
  });
  return { features, gait, subject, left: set.actors[leave] };
}

// ---- the model (one at a time)

let current = null;
let nextModelId = 1;

function modelInfo(entry) {
  const m = entry.model;
  const imp = {};
  for (const t of m.tasks) if (t.trained) imp[t.name] = m.importance(t.name);
  return {
    modelId: entry.id,
    origin: entry.origin,
    sensor: m.sensor,
    featureSet: m.featureSet,
    rateHz: m.rateHz,
    trainedSteps: m.trainedSteps,
    trainedSubjects: m.trainedSubjects,
    tasks: m.tasks,
    featureNames: m.featureNames,
    importance: imp,
    trees: Math.max(0, ...m.tasks.map((t) => t.trees)),
    actors: entry.actors,
    leftOut: entry.leftOut,
    skipped: entry.skipped ?? [],
    fileName: entry.fileName ?? null,
    synthesized: entry.synthesized ?? false,
    subjectNames: entry.subjectNames ?? entry.actors?.map((a) => a.name) ?? null,
  };
}

function keep(model, extra) {
  current?.model.free();
  current = { id: nextModelId++, model, ...extra };
  return modelInfo(current);
}

/** payload: `{placement, rateHz?, featureSet, trees, seed, groupBootstrap?, leaveOut?: actorId}`. */
export function train(db, fewimu, { placement = 'lb', rateHz, featureSet = 'all', trees = 400, seed = 0, groupBootstrap = false, leaveOut = null }, ctx) {
  const set = trainingSet(db, fewimu, { placement, rateHz }, ctx);
  const { features, gait, subject, left } = leaveOut === null ? { features: set.features, gait: set.gait, subject: set.subject, left: null } : withoutActor(set, leaveOut);
  const d = demographics(set.actors);
  const subjects = new Set(subject).size;
  ctx?.progress?.({ stage: 'training', steps: subject.length, subjects, trees, featureSet });
  const table = fewimu.BiometricsTable.fromArrays(features, subject, gait);
  try {
    const model = fewimu.BiometricsModel.train(table, d.gender, d.heightCm, d.ageYears, placement, featureSet, set.rateHz, trees, seed, groupBootstrap);
    const actors = set.actors.filter((a) => a.id !== left?.id).map(({ id, name, gender, heightCm, ageYears, steps }) => ({ id, name, gender, heightCm, ageYears, steps }));
    // Saved with the model, so that a model loaded later knows whom it saw.
    model.subjects = actors.map((a) => a.name);
    return keep(model, {
      origin: 'trained',
      actors,
      leftOut: left ? { id: left.id, name: left.name } : null,
      skipped: set.skipped,
    });
  } finally {
    table.free();
  }
}

/** payload: `{bytes, name}`: a model file (`fewimu biometrics train --out`, or saved here). */
export function loadModel(fewimu, { bytes, name }) {
  let model;
  try {
    model = fewimu.BiometricsModel.fromBytes(bytes);
  } catch (err) {
    throw new Error(`${name}: ${err.message}`);
  }
  const names = model.subjects;
  return keep(model, { origin: 'file', fileName: name, actors: null, leftOut: null, subjectNames: names.length ? names : null });
}

/** The models stored in the open database (schema/015_biometrics_model.sql), without
 * bytes: `[{name, placement, featureSet, rateHz, trainedSubjects, trainedSteps, subjects,
 * synthesized, created}]`. */
export function storedModels(db, fewimu) {
  return db ? fewimu.storedBiometricsModels(db) : [];
}

/** payload: `{name}`: a model stored in the open database becomes the current one. */
export function loadStoredModel(db, fewimu, { name }) {
  const info = storedModels(db, fewimu).find((m) => m.name === name);
  const model = fewimu.loadBiometricsModel(db, String(name));
  return keep(model, { origin: 'stored', fileName: String(name), synthesized: Boolean(info?.synthesized), actors: null, leftOut: null, subjectNames: model.subjects.length ? model.subjects : null });
}

/** The current model's bytes (transferred), to save as a file. */
export function modelBytes({ modelId }) {
  if (!current || current.id !== modelId) throw new Error('this model is no longer in the compute worker (it restarted): train or load it again');
  return current.model.toBytes();
}

// ---- a recording: its steps, and the model's estimate

/** The signal plot: time and vertical acceleration, or a min/max envelope beyond `max`. */
export function signalSeries(vertical, rateHz, max = MAX_SIGNAL_POINTS) {
  const { t, curves: [v], decimated } = envelope([vertical], rateHz, max);
  return { t, v, decimated };
}

/**
 * payload: `{source: {kind: 'file', bytes, name} | {kind: 'db', table, id}, modelId?}`.
 * Segments the recording and, with a model, predicts every step. Returns `{result,
 * buffers}`.
 */
export function analyse(db, fewimu, { source, modelId = null }) {
  let meta = null;
  if (source?.kind === 'db') meta = sources(db, fewimu).find((s) => s.table === source.table && s.id === source.id) ?? null;
  const axes = axesOf(db, fewimu, source);
  if (!axes) throw new Error('choose a recording: a file, or an IMU recording of the database');
  const placement = meta?.placement ?? placementOf(fewimu, source?.name);
  let out;
  let prediction = null;
  if (modelId !== null) {
    if (!current || current.id !== modelId) throw Object.assign(new Error('the model is no longer in the compute worker (it restarted): train or load it again'), { name: 'ModelMissingError' });
    try {
      out = current.model.predict(axes.rateHz, axes.acc, axes.gyr);
    } catch (err) {
      throw new Error(`${axes.name}: ${err.message}`);
    }
    // A trained model knows its actors; a loaded one the subject names saved with it (or
    // nothing, for a file without them).
    const inTraining = current.actors !== null
      ? Boolean(meta?.actor && current.actors.some((a) => a.id === meta.actor.id))
      : current.subjectNames
        ? Boolean(meta?.actor && current.subjectNames.includes(meta.actor.name))
        : null;
    prediction = {
      modelId,
      perStep: out.perStep,
      femaleProbability: out.femaleProbability,
      aggregate: out.aggregate,
      classNames: out.classNames,
      inTraining,
      leftOut: current.leftOut,
    };
  } else {
    try {
      out = fewimu.segmentSteps(axes.rateHz, axes.acc, axes.gyr, placement);
    } catch (err) {
      throw new Error(`${axes.name}: ${err.message}`);
    }
  }
  const signal = signalSeries(out.vertical, out.rateHz);
  const result = {
    name: axes.name,
    format: axes.format,
    path: axes.path,
    rateHz: out.rateHz,
    samples: out.samples,
    durationS: out.samples / out.rateHz,
    filledValues: axes.filledValues,
    missingSamples: axes.missing ?? null,
    warnings: axes.warnings ?? [],
    placement,
    actor: meta?.actor ?? null,
    steps: out.steps,
    stepCount: out.stepCount,
    valleys: out.valleys,
    stepPeriodS: out.stepPeriodS,
    minDistance: out.minDistance,
    minHeightMps2: out.minHeightMps2,
    signal,
    prediction,
  };
  const buffers = [signal.t, signal.v, out.steps, out.valleys];
  if (prediction) {
    for (const v of Object.values(prediction.perStep)) if (v) buffers.push(v);
    if (prediction.femaleProbability) buffers.push(prediction.femaleProbability);
  }
  return { result, buffers: [...new Set(buffers.map((b) => b.buffer))] };
}

/**
 * payload: `{placement, rateHz?, task, validation, featureSet, trees, seed, groupBootstrap}`:
 * one evaluation on the database's training set, with the set's facts, its step and
 * subject levels and each test subject's estimate (named after the actor).
 */
export function evaluate(db, fewimu, { placement = 'lb', rateHz, task = 'gender', validation = '10fold', featureSet = 'all', trees = 400, seed = 0, groupBootstrap = false }, ctx) {
  const set = trainingSet(db, fewimu, { placement, rateHz }, ctx);
  const d = demographics(set.actors);
  ctx?.progress?.({ stage: 'evaluating', steps: set.subject.length, subjects: set.actors.length, trees, task, validation });
  const table = fewimu.BiometricsTable.fromArrays(set.features, set.subject, set.gait);
  try {
    const e = fewimu.evaluateBiometrics(table, d.gender, d.heightCm, d.ageYears, task, validation, featureSet, trees, seed, groupBootstrap);
    delete e.predictions;
    const perSubject = e.perSubject.map((p) => ({ ...p, name: set.actors[p.subject]?.name ?? String(p.subject) }));
    return { ...e, perSubject, placement, rateHz: set.rateHz, steps: set.subject.length, actors: set.actors.length, trees, skippedRecordings: set.skipped };
  } finally {
    table.free();
  }
}

/** What the view's selectors offer: the tasks and the feature names. */
export function catalogue(fewimu) {
  return { tasks: fewimu.biometricsTasks(), featureNames: fewimu.featureNames() };
}
