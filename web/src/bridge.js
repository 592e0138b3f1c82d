// The main thread's side of the compute worker: every call is a promise, can be
// cancelled with an AbortSignal, and rejects with the worker's error (same name and
// message). Messages are {id, action, payload}; replies {id, ok, result} or
// {id, ok: false, error: {name, message, stack}}.

export class WorkerBridge {
  /** @param {Worker} worker */
  constructor(worker) {
    this.worker = worker;
    this.nextId = 1;
    /** @type {Map<number, {resolve: Function, reject: Function, cleanup: Function}>} */
    this.pending = new Map();
    worker.addEventListener('message', (event) => this.#onMessage(event.data));
    worker.addEventListener('error', (event) => {
      event.preventDefault();
      this.#failAll(new Error(`compute worker failed: ${event.message || 'could not start'}`));
    });
    worker.addEventListener('messageerror', () => this.#failAll(new Error('compute worker sent a message that could not be read')));
  }

  /**
   * Runs `action` in the worker.
   * @param {string} action
   * @param {unknown} [payload]
   * @param {{signal?: AbortSignal, transfer?: Transferable[]}} [options]
   */
  call(action, payload, { signal, transfer = [] } = {}) {
    if (signal?.aborted) return Promise.reject(abortError(signal));
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      const onAbort = () => {
        this.pending.delete(id);
        this.worker.postMessage({ id: this.nextId++, action: 'cancel', payload: { id } });
        reject(abortError(signal));
      };
      const cleanup = () => signal?.removeEventListener('abort', onAbort);
      signal?.addEventListener('abort', onAbort, { once: true });
      this.pending.set(id, { resolve, reject, cleanup });
      this.worker.postMessage({ id, action, payload }, transfer);
    });
  }

  terminate() {
    this.worker.terminate();
    this.#failAll(new Error('compute worker terminated'));
  }

  #onMessage({ id, ok, result, error }) {
    const entry = this.pending.get(id);
    if (!entry) return; // cancelled, or the reply to a cancel
    this.pending.delete(id);
    entry.cleanup();
    if (ok) entry.resolve(result);
    else entry.reject(toError(error));
  }

  #failAll(err) {
    for (const { reject, cleanup } of this.pending.values()) {
      cleanup();
      reject(err);
    }
    this.pending.clear();
  }
}

function abortError(signal) {
  return signal?.reason instanceof Error ? signal.reason : new DOMException('The operation was aborted.', 'AbortError');
}

function toError({ name = 'Error', message = 'unknown error', stack } = {}) {
  const err = new Error(message);
  err.name = name;
  if (stack) err.workerStack = stack;
  return err;
}
