// Benchmark cases for live sensors (crates/sensors through the wasm module), run by
// run.mjs:
//
// (a) decode throughput of SensorDecoder in wasm (Node and headless Chromium), Xbus and
//     line protocol, on a Voisard lower-back trial encoded by the project's encoder and
//     tiled to about 8 MB, pushed in 4 KiB chunks as a serial port delivers them; beside
//     baselines measured in the same run over the same bytes: a plain-JavaScript scan
//     (every byte read once: count the Xbus preambles or the newlines, the floor of any
//     decoder written in JS) and, for the line protocol, TextDecoder + split into lines
//     (what a JS decoder would start with).
// (b) end-to-end latency in the built app in headless Chromium: three fake serial ports
//     (lower back, both feet of a Voisard trial, Xbus at 100 Hz) fed in real time, the
//     live worker decoding, assembling 25 Hz frames and reconstructing (setup G, a base of
//     the open database's motions), the page drawing the pose; the latency is from the
//     bytes' arrival on the main thread (performance.now()) to the animation frame after
//     the pose was set, as the view shows it.

const TARGET_BYTES = 8 << 20;
const CHUNK = 4096;

/** Samples of an ImuRecording's rows with values: {counter, acc, gyr, mag}. */
export function samplesOf(fewimu, bytes) {
  const rec = fewimu.readImu(bytes);
  const ch = rec.channels.length;
  const d = rec.data;
  const keep = [];
  for (let s = 0; s < rec.samples; s++) if (Number.isFinite(d[s * ch])) keep.push(s);
  const n = keep.length;
  const out = { n, rateHz: rec.rateHz, counter: new Float64Array(n), timeS: new Float64Array(n), acc: new Float32Array(3 * n), gyr: new Float32Array(3 * n), mag: new Float32Array(3 * n) };
  keep.forEach((s, i) => {
    out.counter[i] = s;
    out.timeS[i] = s / rec.rateHz;
    for (let k = 0; k < 3; k++) {
      out.acc[3 * i + k] = d[s * ch + k];
      out.gyr[3 * i + k] = d[s * ch + 3 + k];
      out.mag[3 * i + k] = d[s * ch + 6 + k];
    }
  });
  rec.free();
  return out;
}

/** The trial encoded by `protocol` (counters continued over `copies` repetitions). */
export function encodeTiled(fewimu, s, protocol, copies) {
  const n = s.n * copies;
  const span = s.counter[s.n - 1] + 1;
  const counter = new Float64Array(n);
  const timeS = new Float64Array(n);
  const acc = new Float32Array(3 * n);
  const gyr = new Float32Array(3 * n);
  const mag = new Float32Array(3 * n);
  for (let c = 0; c < copies; c++) {
    for (let i = 0; i < s.n; i++) {
      counter[c * s.n + i] = s.counter[i] + c * span;
      timeS[c * s.n + i] = (s.counter[i] + c * span) / s.rateHz;
    }
    acc.set(s.acc, c * s.n * 3);
    gyr.set(s.gyr, c * s.n * 3);
    mag.set(s.mag, c * s.n * 3);
  }
  return fewimu.encodeSensors(protocol, ['lb'], s.rateHz, new Uint16Array(n), counter, timeS, acc, gyr, mag, new Float32Array(0));
}

function median(xs) {
  const s = xs.slice().sort((a, b) => a - b);
  return s[Math.floor(s.length / 2)];
}

function time(fn, now, runs) {
  fn();
  const t = [];
  for (let r = 0; r < runs; r++) {
    const t0 = now();
    fn();
    t.push(now() - t0);
  }
  return median(t);
}

/**
 * Rows for format() of cases.mjs. `lowerBack`: the bytes of a Voisard `_lb.txt`.
 */
export function runSensorsDecode(fewimu, lowerBack, now, { runs = 5 } = {}) {
  const s = samplesOf(fewimu, lowerBack);
  const rows = [];
  for (const protocol of ['xbus', 'line']) {
    const one = encodeTiled(fewimu, s, protocol, 1);
    const copies = Math.max(1, Math.round(TARGET_BYTES / one.length));
    const bytes = encodeTiled(fewimu, s, protocol, copies);
    const mb = bytes.length / 1e6;
    let samples = 0;
    const decode = () => {
      const dec = new fewimu.SensorDecoder(protocol);
      samples = 0;
      for (let o = 0; o < bytes.length; o += CHUNK) {
        const b = dec.push(bytes.subarray(o, o + CHUNK));
        samples += b.len;
        b.free();
      }
      const b = dec.finish();
      samples += b.len;
      b.free();
      dec.free();
    };
    const wasmMs = time(decode, now, runs);
    const mbps = (ms) => `${(mb / (ms / 1000)).toFixed(0)} MB/s`;
    const group = `SensorDecoder ${protocol}, ${mb.toFixed(1)} MB in 4 KiB chunks (${(samples / 1e6).toFixed(2)} M samples): ${mbps(wasmMs)}, ${((samples / wasmMs) * 1e3 / 1e6).toFixed(2)} M samples/s`;
    const target = protocol === 'xbus' ? 0xfa : 0x0a;
    let found = 0;
    const scan = () => {
      found = 0;
      for (let o = 0; o < bytes.length; o += CHUNK) {
        const c = bytes.subarray(o, o + CHUNK);
        for (let i = 0; i < c.length; i++) if (c[i] === target) found++;
      }
    };
    const scanMs = time(scan, now, runs);
    rows.push({ group, baseline: `js byte scan: ${mbps(scanMs)}`, baselineMs: scanMs, fewimuMs: wasmMs, ratio: wasmMs / scanMs, mbps: mb / (wasmMs / 1000), baselineMbps: mb / (scanMs / 1000), protocol, found });
    if (protocol === 'line') {
      const td = new TextDecoder();
      const split = () => {
        let lines = 0;
        let carry = '';
        for (let o = 0; o < bytes.length; o += CHUNK) {
          const parts = (carry + td.decode(bytes.subarray(o, o + CHUNK), { stream: true })).split('\n');
          carry = parts.pop();
          lines += parts.length;
        }
        return lines;
      };
      const splitMs = time(split, now, runs);
      rows.push({ group, baseline: `TextDecoder + split: ${mbps(splitMs)}`, baselineMs: splitMs, fewimuMs: wasmMs, ratio: wasmMs / splitMs, mbps: mb / (wasmMs / 1000), baselineMbps: mb / (splitMs / 1000), protocol });
    }
  }
  return rows;
}

/**
 * (b), driven from Node: opens the built app (`openSite`), injects `installFakeSerial`,
 * builds a small base, connects three fake ports and feeds `streams` (base64 chunks of
 * 10 ms each, one array per port, lower back first) in real time for `seconds`. Returns
 * {median, p95, n, frames, receivedMedian, receivedP95 (bytes → the pose's message on the
 * main thread, before drawing), frameMs (median animation-frame interval), quality}.
 */
export async function runSensorsLatency({ openSite, installFakeSerial, streams, seconds = 30, method = 'gccmr' }) {
  const site = await openSite({ viewport: { width: 1280, height: 900 } });
  try {
    await site.context.addInitScript(installFakeSerial);
    const { page } = site;
    await page.goto(`${site.url}#sensors`);
    await page.waitForFunction(() => document.body.dataset.ready === 'true', null, { timeout: 120_000 });
    const opts = await page.evaluate(() => window.fewimu.bridge.call('reconstructionOptions'));
    await page.evaluate((q) => window.fewimu.bridge.call('reconstructionBuild', { query: `${q} LIMIT 16`, name: 'bench', mirror: true }), opts.defaultQuery);
    await page.evaluate(() => window.fewimu.sections.sensors.reloadBases('bench'));
    await page.waitForFunction(() => document.querySelector('#ss-base').value === 'bench', null, { timeout: 60_000 });
    await page.selectOption('#ss-method', method);
    const sites = ['trunk', 'lankle', 'rankle'];
    for (let k = 0; k < streams.length; k++) {
      await page.selectOption('#ss-protocol', 'xbus');
      const id = await page.evaluate((k) => {
        const id = window.__fakeSerial.add({ usbVendorId: 0x2639, usbProductId: 0x0300 + k });
        window.__fakeSerial.answer(id);
        return id;
      }, k);
      await page.click('#ss-connect');
      await page.waitForFunction((i) => window.__fakeSerial.info(i).open, id);
      await page.evaluate(([i, c]) => window.__fakeSerial.push(i, c), [id, streams[k].slice(0, Math.ceil(seconds * 100))]);
      streams[k].id = id;
    }
    // The first 20 ms of each port make the sensors appear; assign them, then play.
    await page.evaluate((ids) => ids.forEach((i) => window.__fakeSerial.play(i, { intervalMs: 5, paceMs: 10 })), streams.map((s) => s.id));
    await page.waitForFunction(() => document.querySelectorAll('.ss-sensor').length === 3, null, { timeout: 30_000 });
    const conns = await page.$$eval('.ss-port', (p) => p.map((x) => x.dataset.conn));
    for (let k = 0; k < 3; k++) await page.selectOption(`.ss-port[data-conn="${conns[k]}"] .ss-site`, sites[k]);
    await page.waitForFunction(() => document.querySelector('#sensors').dataset.pose === 'true', null, { timeout: 60_000 });
    // The view keeps the last 500 latencies (20 s at 25 Hz): the end of the feed.
    await page.waitForFunction((ids) => ids.every((i) => window.__fakeSerial.info(i).queued === 0), streams.map((s) => s.id), { timeout: (seconds + 60) * 1000 }).catch(async (err) => {
      console.log(JSON.stringify(await page.evaluate((ids) => ({ fake: ids.map((i) => ({ ...window.__fakeSerial.info(i), written: undefined })), ports: window.fewimu.sections.sensors.ports, alerts: document.querySelector('#ss-alert').textContent }), streams.map((s) => s.id))));
      throw err;
    });
    const lat = await page.evaluate(() => window.fewimu.sections.sensors.latencies);
    const got = (await page.evaluate(() => window.fewimu.sections.sensors.received)).sort((a, b) => a - b);
    const quality = await page.evaluate(() => window.fewimu.sections.sensors.viewer?.quality);
    const frameMs = await page.evaluate(() => new Promise((res) => {
      const t = [];
      let last = performance.now();
      const f = (now) => {
        t.push(now - last);
        last = now;
        if (t.length < 30) requestAnimationFrame(f);
        else res(t.sort((a, b) => a - b)[15]);
      };
      requestAnimationFrame(f);
    }));
    const frames = await page.evaluate(() => window.fewimu.sections.sensors.frames);
    const contacts = await page.evaluate(() => window.fewimu.sections.sensors.liveContacts);
    const xs = lat.slice().sort((a, b) => a - b);
    const q = (p) => xs[Math.min(xs.length - 1, Math.round(p * (xs.length - 1)))];
    const r = (p) => got[Math.min(got.length - 1, Math.round(p * (got.length - 1)))];
    return { median: q(0.5), p95: q(0.95), n: xs.length, frames, receivedMedian: r(0.5), receivedP95: r(0.95), frameMs, quality, contacts, version: await site.browser.version() };
  } finally {
    await site.close();
  }
}

/** Cuts encoded bytes into chunks of `chunkS` seconds of data (base64). */
export function realTimeChunks(bytes, durationS, chunkS = 0.01) {
  const per = Math.max(1, Math.round((bytes.length / durationS) * chunkS));
  const out = [];
  for (let o = 0; o < bytes.length; o += per) out.push(Buffer.from(bytes.subarray(o, o + per)).toString('base64'));
  return out;
}
