// The helpers every view shares: elements from tag, attributes and children (no
// framework), number and count texts, the result cards, colour keys, the progress row
// of a long job and a zone files are dropped on. One copy; every view imports it.

/** The font of the views' canvas plots. */
export const FONT = '12px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif';

/**
 * @param {string} tag
 * @param {Record<string, any>} [attrs]
 * @param {...(Node|string|null|undefined)} children
 */
export function h(tag, attrs = {}, ...children) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null || v === false) continue;
    if (k.startsWith('on')) el.addEventListener(k.slice(2), v);
    else if (k === 'dataset') Object.assign(el.dataset, v);
    else el.setAttribute(k, v === true ? '' : String(v));
  }
  el.append(...children.filter((c) => c !== null && c !== undefined));
  return el;
}

/** `v` with `digits` decimals and its unit, or a dash when it is not a number. */
export const fmt = (v, digits, unit = '') => (Number.isFinite(v) ? `${v.toFixed(digits)}${unit}` : '—');

/** A vector as `(x, y, z)`, or a dash. */
export const vec = (v, digits = 3) => (v ? `(${Array.from(v, (x) => x.toFixed(digits)).join(', ')})` : '—');

/** `1 sample`, `1,024 samples`. */
export const plural = (n, word) => `${n.toLocaleString('en')} ${word}${n === 1 ? '' : 's'}`;

/** A 0xRRGGBB colour as CSS. */
export const hex = (c) => `#${c.toString(16).padStart(6, '0')}`;

/**
 * A result card: its label, its value's text and a note under it. `value` (when given,
 * also `undefined`) goes to `data-value`; `truth` is a second note (the ground truth);
 * `color` (0xRRGGBB) edges the card.
 * @param {string} key
 * @param {string} label
 * @param {string} text
 * @param {{value?: any, note?: string, truth?: string, color?: number}} [opts]
 */
export function card(key, label, text, opts = {}) {
  const dataset = 'value' in opts ? { key, value: String(opts.value) } : { key };
  const el = h('div', { class: 'an-card', dataset },
    h('div', { class: 'an-card-label' }, label), h('div', { class: 'an-card-value' }, text),
    opts.note ? h('div', { class: 'hint' }, opts.note) : null,
    opts.truth ? h('div', { class: 'hint bm-truth' }, opts.truth) : null);
  if (opts.color !== undefined) el.style.borderTop = `3px solid ${hex(opts.color)}`;
  return el;
}

/** A legend entry: a swatch of `color` (CSS) and its text. */
export function swatch(color, text, cls = '') {
  const s = h('span', { class: cls ? `swatch ${cls}` : 'swatch' });
  s.style.background = color;
  return h('span', { class: 'an-key' }, s, ` ${text}`);
}

/** The progress row of a long job: `#<prefix>-progress` with its bar, text and Cancel. */
export function progressRow(prefix) {
  const bar = h('progress', { id: `${prefix}-progress-bar`, max: 1 });
  const text = h('span', { id: `${prefix}-progress-text` });
  const cancel = h('button', { type: 'button', id: `${prefix}-cancel` }, 'Cancel');
  const el = h('div', { class: 'bm-progress', id: `${prefix}-progress`, hidden: true, role: 'status' }, bar, text, cancel);
  return { el, bar, text, cancel };
}

/**
 * One long job at a time on a progress row (`progressRow`): `start(kind, text)` aborts the
 * one running, shows the row with the elapsed time (`job.text` may change as it goes),
 * marks `root.dataset.job` and disables `buttons`; `end(job)` undoes that if `job` is
 * still the current one (and says whether it was); Cancel aborts the job's controller.
 */
export function jobRow(row, root, buttons) {
  let job = null;
  let tick = null;
  const show = () => {
    if (job) row.text.textContent = `${job.text} · ${((performance.now() - job.t0) / 1000).toFixed(0)} s`;
  };
  row.cancel.addEventListener('click', () => job?.controller.abort());
  return {
    get current() {
      return job;
    },
    start(kind, text) {
      job?.controller.abort();
      job = { controller: new AbortController(), kind, t0: performance.now(), text };
      row.el.hidden = false;
      row.bar.removeAttribute('value');
      show();
      clearInterval(tick);
      tick = setInterval(show, 500);
      root.dataset.job = kind;
      for (const b of buttons) b.disabled = true;
      return job;
    },
    end(mine) {
      if (job !== mine) return false;
      job = null;
      clearInterval(tick);
      row.el.hidden = true;
      delete root.dataset.job;
      for (const b of buttons) b.disabled = false;
      return true;
    },
  };
}

/** Whether a drag carries files. */
export const isFileDrag = (e) => [...(e.dataTransfer?.types ?? [])].includes('Files');

/**
 * Makes `zone` take dropped files (and open `fileInput` on Enter or Space): `take`
 * gets the list. The drop stops here: the Library's guard against stray drops must not
 * veto it.
 */
export function dropFiles(zone, fileInput, take) {
  const over = (e) => {
    if (!isFileDrag(e)) return;
    e.preventDefault();
    e.stopPropagation();
    e.dataTransfer.dropEffect = 'copy';
    zone.classList.add('over');
  };
  zone.addEventListener('dragenter', over);
  zone.addEventListener('dragover', over);
  zone.addEventListener('dragleave', (e) => !zone.contains(e.relatedTarget) && zone.classList.remove('over'));
  zone.addEventListener('drop', (e) => {
    e.preventDefault();
    e.stopPropagation();
    zone.classList.remove('over');
    take([...(e.dataTransfer?.files ?? [])]);
  });
  zone.addEventListener('keydown', (e) => {
    if (e.target === zone && (e.key === 'Enter' || e.key === ' ')) {
      e.preventDefault();
      fileInput.click();
    }
  });
}
