// The Reconstruction view's client of the compute worker: knowledge bases built from the
// skeletal takes of an SQL query's motions and stored in the database, and a test
// motion reconstructed by OLNG and GCCMR from simulated sensors. The worker's side:
// worker/reconstruction.js.

/** @typedef {import('./types.js').Bridge} Bridge */
/** @template [P=unknown] @typedef {import('./types.js').CallOptions<P>} CallOptions */
/** @typedef {import('fewimu').KnowledgeBaseInfo} KnowledgeBaseInfo */
/** @typedef {import('fewimu').SkeletalMotion} SkeletalMotion */
/** @typedef {import('fewimu').ReconstructionOptions} ReconstructionOptions */
/** @typedef {import('fewimu').StageTimes} StageTimes */

/**
 * What the view offers: the stored bases, a default base query and its name, the test
 * motions (every motion with a skeletal take) and a walking one to start with.
 * @typedef {object} ReconstructionChoices
 * @property {KnowledgeBaseInfo[]} bases
 * @property {string} defaultQuery
 * @property {string} defaultName
 * @property {(SkeletalMotion & {tbl: string})[]} motions
 * @property {number | null} defaultMotionId
 */

/**
 * @typedef {object} BuildPayload
 * @property {string} query  SQL whose `motion_id` (else `id`) column selects the motions
 * @property {string} name  the stored base's
 * @property {boolean} [mirror]  add every clip mirrored
 * @property {string} [sites]  a site map's JSON text, for skeletons whose joint names the
 *   rules do not know (`fewimu reconstruct build --sites`)
 */

/**
 * Per take read, per clip computed (mirrored copies count), then saving.
 * @typedef {{stage: 'loading', done: number, total: number, clip: string} | {stage: 'building', done: number, total: number} | {stage: 'saving'}} BuildProgress
 */

/**
 * @typedef {object} BuildResult
 * @property {string} name
 * @property {number} frames
 * @property {number} clips
 * @property {boolean} mirrored
 * @property {number} buildMs
 * @property {number} takes
 * @property {string[]} skipped  takes of another joint layout, and why
 * @property {number} skippedMotions  motions without a skeletal take
 * @property {KnowledgeBaseInfo[]} bases  the stored bases now
 */

/** @typedef {{deleted: boolean, bases: KnowledgeBaseInfo[]}} RemoveResult */

/** @typedef {'olng' | 'gccmr'} Method */

/**
 * @typedef {object} RunPayload
 * @property {string} base  a stored base's name
 * @property {number} motionId  the test motion (left out of the base by name when it is in it)
 * @property {string} [setup]  A–H ('E')
 * @property {Method[]} [methods]  both by default
 * @property {boolean} [noise]  the Xsens MTx's sensor noise
 * @property {'annotated' | 'estimated'} [contacts]  from the kinematics, or the trunk's gait detector
 * @property {ReconstructionOptions} [options]
 */

/**
 * @typedef {{stage: 'input'} | {stage: 'kd-tree', frames: number} | {stage: 'reconstructing', method: Method, done: number, total: number}} RunProgress
 */

/**
 * One method's reconstruction: frames × joints × 7 poses, the per-frame error.
 * @typedef {{fk: Float32Array, errorCm: Float32Array, rmsCm: number, times: StageTimes, fallbacks: number}} MethodResult
 */

/**
 * @typedef {object} RunResult
 * @property {string} name
 * @property {number} motionId
 * @property {string} base
 * @property {number} baseFrames
 * @property {boolean} leftOut  the motion was in the base and was left out
 * @property {string} setup
 * @property {number} k
 * @property {number} kdBuildMs
 * @property {number} frames
 * @property {number} rateHz
 * @property {string[]} names
 * @property {Int32Array} parents
 * @property {{fk: Float32Array}} truth
 * @property {Uint8Array} contacts  frames × 2 foot states
 * @property {string | null} contactsNote  why estimated contacts are unreliable
 * @property {boolean} noise
 * @property {Partial<Record<Method, MethodResult>>} methods
 */

export class ReconstructionClient {
  /** @type {Bridge} */
  #bridge;

  /** @param {Bridge} bridge */
  constructor(bridge) {
    this.#bridge = bridge;
  }

  /** @param {CallOptions} [options] @returns {Promise<ReconstructionChoices>} */
  options(options) {
    return this.#bridge.call('reconstructionOptions', undefined, options);
  }

  /** Builds a base and stores it in the database. @param {BuildPayload} payload @param {CallOptions<BuildProgress>} [options] @returns {Promise<BuildResult>} */
  build(payload, options) {
    return this.#bridge.call('reconstructionBuild', payload, options);
  }

  /** Deletes a stored base. @param {{name: string}} payload @param {CallOptions} [options] @returns {Promise<RemoveResult>} */
  remove(payload, options) {
    return this.#bridge.call('reconstructionDelete', payload, options);
  }

  /** Reconstructs a test motion; the poses and errors are transferred.
   * @param {RunPayload} payload @param {CallOptions<RunProgress>} [options] @returns {Promise<RunResult>} */
  run(payload, options) {
    return this.#bridge.call('reconstructionRun', payload, options);
  }
}
