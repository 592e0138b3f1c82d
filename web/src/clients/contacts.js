// The Analysis view's client of the compute worker: ground contacts from one lower-trunk
// IMU (a file or a database recording), and the §3.3.1 pre-processing of an acceleration.
// The worker's side: worker/contacts.js.

/** @typedef {import('./types.js').Bridge} Bridge */
/** @template [P=unknown] @typedef {import('./types.js').CallOptions<P>} CallOptions */
/** @typedef {import('./types.js').ImuSource} ImuSource */

/**
 * An IMU recording of the database, lower-back sensors first.
 * @typedef {object} ContactsSource
 * @property {'xsens_file' | 'imu_file'} table
 * @property {number} id
 * @property {string} motion
 * @property {string} actors
 * @property {string} path  its short path
 * @property {string} sensor
 * @property {string} joint  '' when unknown
 * @property {number} frames
 * @property {number} rateHz
 * @property {boolean} gyroscope
 */

/**
 * @typedef {object} ContactsPayload
 * @property {ImuSource} source  a file's bytes are best listed in `transfer`
 * @property {{text: string, name: string}} [labels]  a Voisard `<s>-<t>.json`: the ground truth
 * @property {'gait' | 'causal' | 'dissertation'} [method]
 * @property {number[] | 'auto'} [forwardAxis]  the trunk sensor's forward axis, or by its mounting
 * @property {number} [floorDb]  the spectrogram's floor (−20 dB)
 */

/**
 * Run-length contact states `[start, end, state, …]` per foot (end exclusive).
 * @typedef {{left: Uint32Array, right: Uint32Array}} ContactRuns
 */

/**
 * @typedef {object} ContactsResult
 * @property {string} name
 * @property {string} format
 * @property {string} method
 * @property {number[]} forwardAxis
 * @property {number} rateHz
 * @property {number} frames
 * @property {number} durationS
 * @property {number} filledValues
 * @property {number | null} missingSamples
 * @property {string[]} warnings
 * @property {{t: Float64Array, norm: Float32Array, vertical: Float32Array, decimated: number}} signal  the input plot (a min/max envelope when `decimated` > 1)
 * @property {{t: Float32Array, f: Float32Array, db: Float32Array, total: number, inBand: number}} points  the reassigned spectrogram, weakest first
 * @property {number} floorDb
 * @property {ContactRuns} detected
 * @property {Uint32Array} stepIc  initial contacts, frames
 * @property {Uint8Array} stepFoot
 * @property {(ContactRuns & {name: string, icFrames: Float64Array, icFoot: Uint8Array, regions: Uint32Array}) | null} truth  from `labels`
 * @property {{steps: number, cadenceStepsPerMin: number, reliablePct: number, metrics?: any}} summary  `metrics` against `labels`
 */

/**
 * @typedef {object} PreprocessPayload
 * @property {Float32Array} acc  interleaved x, y, z, m/s²
 * @property {number} rateInHz
 * @property {number} [rateOutHz]
 * @property {number} [window]
 * @property {number} [gMps2]
 */

export class ContactsClient {
  /** @type {Bridge} */
  #bridge;

  /** @param {Bridge} bridge */
  constructor(bridge) {
    this.#bridge = bridge;
  }

  /** The database's IMU recordings the view can run on. @param {CallOptions} [options] @returns {Promise<ContactsSource[]>} */
  sources(options) {
    return this.#bridge.call('contactsSources', undefined, options);
  }

  /** Runs the detector; the plotted arrays are transferred. Null: cancelled while running.
   * @param {ContactsPayload} payload @param {CallOptions} [options] @returns {Promise<ContactsResult | null>} */
  analyse(payload, options) {
    return this.#bridge.call('contactsAnalyse', payload, options);
  }

  /** ‖a‖ − g, resampled and smoothed (the §3.3.1 pipeline; transferred).
   * @param {PreprocessPayload} payload @param {CallOptions} [options] @returns {Promise<Float32Array>} */
  preprocessAcc(payload, options) {
    return this.#bridge.call('preprocessAcc', payload, options);
  }
}
