// Live plots of the Sensors view: a ring of each sensor's last seconds of acceleration,
// drawn on a canvas when the page's animation frame asks (never per sample), and the
// contact strip (left/right foot states over the last seconds).

const COLORS = ['#e0453a', '#3aa655', '#3a7be0'];
const FONT = '11px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif';

export class Ring {
  /** @param {number} capacity samples kept */
  constructor(capacity) {
    this.capacity = capacity;
    this.t = new Float64Array(capacity);
    this.v = new Float32Array(capacity * 3);
    this.start = 0;
    this.length = 0;
    this.version = 0;
  }

  push(tS, x, y, z) {
    const i = (this.start + this.length) % this.capacity;
    this.t[i] = tS;
    this.v[3 * i] = x;
    this.v[3 * i + 1] = y;
    this.v[3 * i + 2] = z;
    if (this.length < this.capacity) this.length++;
    else this.start = (this.start + 1) % this.capacity;
    this.version++;
  }

  /** Grows to hold `capacity` samples (a faster sensor than assumed). */
  grow(capacity) {
    if (capacity <= this.capacity) return;
    const t = new Float64Array(capacity);
    const v = new Float32Array(capacity * 3);
    for (let k = 0; k < this.length; k++) {
      const i = (this.start + k) % this.capacity;
      t[k] = this.t[i];
      v.set(this.v.subarray(3 * i, 3 * i + 3), 3 * k);
    }
    Object.assign(this, { t, v, capacity, start: 0 });
  }

  last() {
    return this.length ? this.t[(this.start + this.length - 1) % this.capacity] : NaN;
  }
}

/** Draws the ring's last `spanS` seconds (x, y, z) on `canvas`, scaled to the canvas'
 * CSS size. Returns false when nothing changed since the last call. */
export function drawRing(canvas, ring, spanS = 5, unit = 'm/s²') {
  if (canvas.dataset.version === String(ring.version) && canvas.width) return false;
  canvas.dataset.version = String(ring.version);
  const w = Math.max(120, Math.floor(canvas.clientWidth || 300));
  const hgt = Math.max(50, Math.floor(canvas.clientHeight || 90));
  const dpr = Math.min(window.devicePixelRatio || 1, 2);
  if (canvas.width !== w * dpr || canvas.height !== hgt * dpr) {
    canvas.width = w * dpr;
    canvas.height = hgt * dpr;
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, hgt);
  ctx.fillStyle = '#0b1118';
  ctx.fillRect(0, 0, w, hgt);
  if (!ring.length) {
    ctx.fillStyle = '#93a4b5';
    ctx.font = FONT;
    ctx.fillText('waiting for samples…', 8, hgt / 2);
    return true;
  }
  const tEnd = ring.last();
  const tStart = tEnd - spanS;
  let lo = Infinity;
  let hi = -Infinity;
  for (let k = 0; k < ring.length; k++) {
    const i = (ring.start + k) % ring.capacity;
    if (ring.t[i] < tStart) continue;
    for (let d = 0; d < 3; d++) {
      const x = ring.v[3 * i + d];
      if (x < lo) lo = x;
      if (x > hi) hi = x;
    }
  }
  if (!Number.isFinite(lo)) {
    lo = -1;
    hi = 1;
  }
  const pad = Math.max(0.5, (hi - lo) * 0.08);
  lo -= pad;
  hi += pad;
  const left = 34;
  const x = (t) => left + ((t - tStart) / spanS) * (w - left - 4);
  const y = (v) => 4 + (1 - (v - lo) / (hi - lo)) * (hgt - 16);
  // Grid: zero line and the range.
  ctx.strokeStyle = '#233140';
  ctx.lineWidth = 1;
  ctx.beginPath();
  if (lo < 0 && hi > 0) {
    ctx.moveTo(left, y(0));
    ctx.lineTo(w, y(0));
  }
  for (let s = Math.ceil(tStart); s <= tEnd; s++) {
    ctx.moveTo(x(s), 4);
    ctx.lineTo(x(s), hgt - 12);
  }
  ctx.stroke();
  ctx.fillStyle = '#93a4b5';
  ctx.font = FONT;
  ctx.fillText(hi.toFixed(0), 2, 12);
  ctx.fillText(lo.toFixed(0), 2, hgt - 12);
  ctx.fillText(`${unit} · last ${spanS} s`, left + 2, hgt - 1);
  for (let d = 0; d < 3; d++) {
    ctx.strokeStyle = COLORS[d];
    ctx.lineWidth = 1.2;
    ctx.beginPath();
    let started = false;
    let lastPx = -1;
    for (let k = 0; k < ring.length; k++) {
      const i = (ring.start + k) % ring.capacity;
      const t = ring.t[i];
      if (t < tStart) continue;
      const v = ring.v[3 * i + d];
      if (!Number.isFinite(v)) {
        started = false;
        continue;
      }
      const px = x(t);
      // At most two points per pixel column.
      if (started && px - lastPx < 0.5) continue;
      lastPx = px;
      if (started) ctx.lineTo(px, y(v));
      else ctx.moveTo(px, y(v));
      started = true;
    }
    ctx.stroke();
  }
  return true;
}

/** Left/right foot states (0 unreliable grey, 1 contact black, 2 no contact white) of
 * the last `spanS` seconds at `rateHz`, newest on the right. */
export function drawContacts(canvas, left, right, rateHz, spanS = 10) {
  const w = Math.max(120, Math.floor(canvas.clientWidth || 300));
  const hgt = 36;
  const dpr = Math.min(window.devicePixelRatio || 1, 2);
  if (canvas.width !== w * dpr || canvas.height !== hgt * dpr) {
    canvas.width = w * dpr;
    canvas.height = hgt * dpr;
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.fillStyle = '#0b1118';
  ctx.fillRect(0, 0, w, hgt);
  const n = Math.min(left.length, Math.ceil(spanS * rateHz));
  const label = 16;
  const width = w - label;
  const fill = ['#6b7785', '#000000', '#ffffff'];
  ctx.font = FONT;
  ctx.fillStyle = '#93a4b5';
  ctx.fillText('L', 3, 13);
  ctx.fillText('R', 3, 31);
  for (const [row, states] of [[0, left], [1, right]]) {
    const y0 = 3 + row * 17;
    ctx.fillStyle = fill[0];
    ctx.fillRect(label, y0, width, 13);
    const first = states.length - n;
    let k = 0;
    while (k < n) {
      const s = states[first + k];
      let e = k + 1;
      while (e < n && states[first + e] === s) e++;
      ctx.fillStyle = fill[s] ?? fill[0];
      const x0 = label + width - ((n - k) / (spanS * rateHz)) * width;
      const x1 = label + width - ((n - e) / (spanS * rateHz)) * width;
      ctx.fillRect(x0, y0, Math.max(1, x1 - x0), 13);
      k = e;
    }
  }
}
