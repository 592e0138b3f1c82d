// The Biometrics view's client of the compute worker: gender, height and age from single
// walking steps of one IMU — the tasks, the database's labelled recordings, a
// recording's steps and estimate, the model (trained, loaded from a file or from the
// database; one at a time, in the worker), its bytes, and evaluation. The worker's side:
// worker/biometrics.js.

/** @typedef {import('./types.js').Bridge} Bridge */
/** @template [P=unknown] @typedef {import('./types.js').CallOptions<P>} CallOptions */
/** @typedef {import('./types.js').ImuSource} ImuSource */
/** @typedef {import('fewimu').ActorInfo} ActorInfo */

/** A sensor placement: `lb` (lower back), `lf`, `rf` (feet), or another the core names. @typedef {'lb' | 'lf' | 'rf' | string} Placement */

/** The dissertation's sets (`all`, `acc`, `gyr`) and issue 22's gait sets. @typedef {'all' | 'acc' | 'gyr' | 'gait' | 'gait-step' | 'all+gait'} FeatureSet */

/** @typedef {{name: string, classes: string[], regression: boolean, unit: string | null}} BiometricsTask */

/** @typedef {{tasks: BiometricsTask[], featureNames: string[]}} Catalogue */

/**
 * An IMU recording of the database with its placement and its one actor's demographics.
 * @typedef {object} BiometricsSource
 * @property {'xsens_file' | 'imu_file'} table
 * @property {number} id
 * @property {number} motionId
 * @property {string} motion
 * @property {string} path
 * @property {string} sensor
 * @property {string} joint
 * @property {Placement | null} placement
 * @property {number} frames
 * @property {number} rateHz
 * @property {boolean} gyroscope
 * @property {ActorInfo | null} actor
 */

/**
 * @typedef {object} AnalysePayload
 * @property {ImuSource} source  a file's bytes are best listed in `transfer`
 * @property {number | null} [modelId]  the current model's: predict every step
 */

/**
 * A model's estimate of a recording.
 * @typedef {object} Prediction
 * @property {number} modelId
 * @property {Record<string, Float64Array | null>} perStep  class probabilities (steps × classes) or values per step, per task
 * @property {Float64Array | null} femaleProbability
 * @property {any} aggregate  `{gender, height, age: {class, name, confidence, agreement} | null, height_cm, age_years: {mean, sd} | null}`
 * @property {Record<string, string[]>} classNames
 * @property {boolean | null} inTraining  the recording's actor was trained on (null: unknown)
 * @property {{id: number, name: string} | null} leftOut
 */

/**
 * @typedef {object} BiometricsAnalysis
 * @property {string} name
 * @property {string} format
 * @property {string} path
 * @property {number} rateHz
 * @property {number} samples
 * @property {number} durationS
 * @property {number} filledValues
 * @property {number | null} missingSamples
 * @property {string[]} warnings
 * @property {Placement | null} placement
 * @property {ActorInfo | null} actor
 * @property {Uint32Array} steps  [start, end) pairs, samples
 * @property {number} stepCount
 * @property {Uint32Array} valleys
 * @property {number} stepPeriodS
 * @property {number} minDistance
 * @property {number} minHeightMps2
 * @property {{t: Float64Array, v: Float32Array, decimated: number}} signal  the vertical acceleration (a min/max envelope when `decimated` > 1)
 * @property {Prediction | null} prediction  with a model
 */

/**
 * @typedef {object} TrainPayload
 * @property {Placement} [placement]  'lb'
 * @property {number} [rateHz]  the placement's usual rate when left out
 * @property {FeatureSet} [featureSet]
 * @property {number} [trees]  per task (400)
 * @property {number} [seed]
 * @property {number | null} [leaveOut]  an actor id left out of the training
 */

/**
 * Progress while the training set's features are computed (per recording), then the
 * training or the evaluation.
 * @typedef {{stage: 'features', done: number, total: number, path: string}
 *   | {stage: 'training', steps: number, subjects: number, trees: number, featureSet: string}
 *   | {stage: 'evaluating', steps: number, subjects: number, trees: number, task: string, validation: string}} BiometricsProgress
 */

/** @typedef {{id: number, name: string, gender: string | null, heightCm: number | null, ageYears: number | null, steps: number}} TrainedActor */

/**
 * The current model of the worker (its bytes stay there).
 * @typedef {object} ModelInfo
 * @property {number} modelId
 * @property {'trained' | 'file' | 'stored'} origin
 * @property {string} sensor  the placement trained on
 * @property {string} featureSet
 * @property {number} rateHz
 * @property {number} trainedSteps
 * @property {number} trainedSubjects
 * @property {{name: string, classes: string[], regression: boolean, unit: string | null, trained: boolean, trees: number}[]} tasks
 * @property {string[]} featureNames
 * @property {Record<string, Float64Array>} importance  percent per feature, per trained task
 * @property {number} trees
 * @property {TrainedActor[] | null} actors  a trained model's
 * @property {{id: number, name: string} | null} leftOut
 * @property {string[]} skipped  recordings not used, and why
 * @property {string | null} fileName
 * @property {boolean} synthesized
 * @property {string[] | null} subjectNames
 */

/**
 * A model stored in the open database (without its bytes).
 * @typedef {object} StoredModel
 * @property {string} name
 * @property {Placement} placement
 * @property {string} featureSet
 * @property {number} rateHz
 * @property {number} trainedSubjects
 * @property {number} trainedSteps
 * @property {string[]} subjects
 * @property {boolean} synthesized
 * @property {string} created
 */

/**
 * @typedef {object} EvaluatePayload
 * @property {Placement} [placement]
 * @property {number} [rateHz]
 * @property {string} [task]  a task's name ('gender')
 * @property {'10fold' | 'subject' | '10fold_steps' | 'loso'} [validation]
 * @property {FeatureSet} [featureSet]
 * @property {number} [trees]
 * @property {number} [seed]
 * @property {boolean} [groupBootstrap]  each tree's bootstrap draws subjects, not steps
 */

/**
 * The figures of one level: every test step, or each test subject from all their steps.
 * Intervals are 95 %: Wilson for rates, a subject bootstrap for the RMSE.
 * @typedef {object} EvaluationLevel
 * @property {'step' | 'subject'} level
 * @property {number} n  steps or subjects counted
 * @property {number} nSubjects
 * @property {number | null} classRatePct
 * @property {[number, number] | null} ci95Pct
 * @property {number | null} baselineClassRatePct  the training majority's, in each fold
 * @property {number | null} rmse
 * @property {[number, number] | null} rmseCi95
 * @property {number | null} mae
 * @property {number | null} baselineRmse  the training mean's
 */

/**
 * One test subject's estimate from all their steps.
 * @typedef {object} SubjectEstimate
 * @property {number} subject  index into the set's actors
 * @property {string} name  the actor's name
 * @property {number} steps
 * @property {string | number | null} truth  a class name or the value
 * @property {string | number | null} estimate
 * @property {boolean} right
 * @property {number | null} probability  the estimate's mean probability
 * @property {number} low  a class: Wilson 95 % interval of its step agreement (%); a value: 2.5th percentile of the steps' values
 * @property {number} high
 * @property {string | number | null} baseline
 */

/**
 * One evaluation (the core's `evaluateBiometrics` without `predictions`) with the training set's facts.
 * @typedef {object} Evaluation
 * @property {string} task
 * @property {string} validation
 * @property {string} featureSet
 * @property {boolean} regression
 * @property {string | null} unit
 * @property {string[]} classNames
 * @property {number} testRows
 * @property {number} excludedRows
 * @property {number} subjects
 * @property {string[]} skippedFolds
 * @property {number[][] | null} confusion  rows true class, columns predicted
 * @property {number | null} classRatePct
 * @property {number | null} sensitivityPct
 * @property {number | null} specificityPct
 * @property {number | null} ppvPct
 * @property {number | null} chi2P
 * @property {number | null} subjectRatePct
 * @property {{group: string, steps: number, rmse: number}[]} rmse
 * @property {string[]} featureNames
 * @property {Float64Array} importancePct
 * @property {boolean} groupBootstrap
 * @property {EvaluationLevel[]} levels
 * @property {SubjectEstimate[]} perSubject
 * @property {number} trainingSubjects  the fewest subjects a fold trained on
 * @property {number} minTrainingSubjects  fewer than this: the estimate does not carry over to new people
 * @property {Placement} placement
 * @property {number} rateHz
 * @property {number} steps
 * @property {number} actors
 * @property {number} trees
 * @property {string[]} skippedRecordings
 */

export class BiometricsClient {
  /** @type {Bridge} */
  #bridge;

  /** @param {Bridge} bridge */
  constructor(bridge) {
    this.#bridge = bridge;
  }

  /** The tasks and the feature names. @param {CallOptions} [options] @returns {Promise<Catalogue>} */
  catalogue(options) {
    return this.#bridge.call('biometricsCatalogue', undefined, options);
  }

  /** The database's IMU recordings with placement and demographics. @param {CallOptions} [options] @returns {Promise<BiometricsSource[]>} */
  sources(options) {
    return this.#bridge.call('biometricsSources', undefined, options);
  }

  /** A recording's steps and, with `modelId`, the estimate; the arrays are transferred.
   * Rejects with `ModelMissingError` when the model is gone (the worker restarted).
   * @param {AnalysePayload} payload @param {CallOptions} [options] @returns {Promise<BiometricsAnalysis>} */
  analyse(payload, options) {
    return this.#bridge.call('biometricsAnalyse', payload, options);
  }

  /** Trains a model on the database's labelled recordings; it becomes the current one.
   * @param {TrainPayload} payload @param {CallOptions<BiometricsProgress>} [options] @returns {Promise<ModelInfo>} */
  train(payload, options) {
    return this.#bridge.call('biometricsTrain', payload, options);
  }

  /** A model file becomes the current model. @param {{bytes: Uint8Array, name: string}} payload @param {CallOptions} [options] @returns {Promise<ModelInfo>} */
  loadModel(payload, options) {
    return this.#bridge.call('biometricsLoadModel', payload, options);
  }

  /** The models stored in the open database. @param {CallOptions} [options] @returns {Promise<StoredModel[]>} */
  storedModels(options) {
    return this.#bridge.call('biometricsStoredModels', undefined, options);
  }

  /** A stored model becomes the current one. @param {{name: string}} payload @param {CallOptions} [options] @returns {Promise<ModelInfo>} */
  loadStored(payload, options) {
    return this.#bridge.call('biometricsLoadStored', payload, options);
  }

  /** A stored model's bytes, transferred (for the live worker). @param {{name: string}} payload @param {CallOptions} [options] @returns {Promise<Uint8Array>} */
  storedModelBytes(payload, options) {
    return this.#bridge.call('biometricsStoredModelBytes', payload, options);
  }

  /** The current model's bytes, transferred. @param {{modelId: number}} payload @param {CallOptions} [options] @returns {Promise<Uint8Array>} */
  modelBytes(payload, options) {
    return this.#bridge.call('biometricsModelBytes', payload, options);
  }

  /** One evaluation on the database's training set.
   * @param {EvaluatePayload} payload @param {CallOptions<BiometricsProgress>} [options] @returns {Promise<Evaluation>} */
  evaluate(payload, options) {
    return this.#bridge.call('biometricsEvaluate', payload, options);
  }
}
