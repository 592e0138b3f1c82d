#!/usr/bin/env node
// Prints what firmware/fewimu-line/fewimu-line.ino sends, byte for byte, from a
// synthetic MPU-6050 (raw counts of a still pose, then a sine motion) instead of the
// sensor: the header, then one CSV sample line per 10 ms slot. Node, no dependencies.
//
//   node firmware/emulate.mjs [--seconds 10] [--signal still|sine|both] [--skip-every N]
//                             [--seed 1] [--realtime]
//
//   --seconds     length of the recording (default 10)
//   --signal      still: gravity on +z and sensor noise; sine: 1 Hz / 0.5 Hz sines on
//                 every axis; both (default): 2 s still, then the sines
//   --skip-every  skip every N-th slot, as the sketch does when it falls behind (the
//                 host must count them as dropped packets)
//   --realtime    one line per 10 ms on the clock, and '?' on stdin sends the header,
//                 e.g. to feed a pseudo-terminal; without it everything is printed at once
//   --raw         print the synthetic sensor's raw counts instead (ax ay az gx gy gz per
//                 served slot), the input of the sketch's host build (firmware/host/)
//
// formatSample() and the header below are a line-for-line transcription of the sketch's
// (crates/sensors/tests/firmware.rs decodes this output and checks the two files agree):
// change both together.

// ---- settings (the sketch's) ------------------------------------------------------------
const RATE_HZ = 100;
const HEADER_EVERY_S = 10;

const HEADER =
  "#fewimu-line 1 rate_hz=100 format=csv sensors=imu0" +
  " channels=counter,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z" +
  " acc_unit=g gyr_unit=deg/s counter_mod=4294967296 checksum=xor device=MPU-6050";

const ACC_NUM = 3125, ACC_DEN = 128, ACC_DECIMALS = 5;
const GYR_NUM = 2000, GYR_DEN = 131, GYR_DECIMALS = 3;

// ---- line formatting (the sketch's, with C's integer division as Math.trunc) ------------
let line = [];

function put(c) {
  if (line.length < 96 - 1) line.push(c);
}

function putUnsigned(v) {
  const d = [];
  do {
    d.push(String.fromCharCode(48 + (v % 10)));
    v = Math.floor(v / 10);
  } while (v > 0);
  while (d.length > 0) put(d.pop());
}

function divRound(n, d) {
  return n >= 0 ? Math.trunc((n + Math.trunc(d / 2)) / d) : -Math.trunc((-n + Math.trunc(d / 2)) / d);
}

function putFixed(raw, num, den, decimals) {
  const scaled = divRound(raw * num, den);
  const mag = scaled < 0 ? -scaled : scaled;
  let unit = 1;
  for (let i = 0; i < decimals; i++) unit *= 10;
  if (scaled < 0) put("-");
  putUnsigned(Math.floor(mag / unit));
  put(".");
  const frac = mag % unit;
  for (let p = Math.floor(unit / 10); p > 0; p = Math.floor(p / 10)) put(String.fromCharCode(48 + (Math.floor(frac / p) % 10)));
}

const HEX_DIGITS = "0123456789ABCDEF";

function formatSample(counter, raw) {
  line = [];
  for (const c of "imu0") put(c);
  put(",");
  putUnsigned(counter);
  for (let i = 0; i < 3; i++) {
    put(",");
    putFixed(raw[i], ACC_NUM, ACC_DEN, ACC_DECIMALS);
  }
  for (let i = 3; i < 6; i++) {
    put(",");
    putFixed(raw[i], GYR_NUM, GYR_DEN, GYR_DECIMALS);
  }
  let x = 0;
  for (let i = 0; i < line.length; i++) x ^= line[i].charCodeAt(0);
  put("*");
  put(HEX_DIGITS[x >> 4]);
  put(HEX_DIGITS[x & 15]);
  put("\n");
  return line.join("");
}

// ---- the synthetic sensor ---------------------------------------------------------------
function option(name, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 && i + 1 < process.argv.length ? process.argv[i + 1] : fallback;
}
const seconds = Number(option("seconds", "10"));
const signal = option("signal", "both");
const skipEvery = Number(option("skip-every", "0"));
let seed = Number(option("seed", "1")) >>> 0;
const realtime = process.argv.includes("--realtime");
const rawOnly = process.argv.includes("--raw");
if (!(seconds >= 0) || !["still", "sine", "both"].includes(signal) || !(skipEvery >= 0)) {
  process.stderr.write("usage: node firmware/emulate.mjs [--seconds S] [--signal still|sine|both] [--skip-every N] [--seed K] [--realtime]\n");
  process.exit(2);
}

// Sensor noise: a small LCG, +-4 counts (about 1 mg and 0.06 deg/s).
function noise() {
  seed = (Math.imul(seed, 1664525) + 1013904223) >>> 0;
  return (seed >>> 24) % 9 - 4;
}
const int16 = (v) => Math.max(-32768, Math.min(32767, Math.round(v)));

// Raw counts at slot i: 4096 LSB/g, 65.5 LSB/(deg/s).
function mpuRead(i) {
  const t = i / RATE_HZ;
  const moving = signal === "sine" || (signal === "both" && t >= 2);
  const a = moving ? Math.sin(2 * Math.PI * 1.0 * t) : 0;
  const g = moving ? Math.sin(2 * Math.PI * 0.5 * t) : 0;
  return [
    int16(4096 * 0.5 * a + noise()),
    int16(4096 * 0.25 * a + noise()),
    int16(4096 * (1 + 0.75 * a) + noise()),
    int16(65.5 * 90 * g + noise()),
    int16(65.5 * -45 * g + noise()),
    int16(65.5 * 180 * g + noise()),
  ];
}

// ---- the sketch's loop, slot by slot ----------------------------------------------------
const slots = Math.round(seconds * RATE_HZ);
let counter = 0;
const out = [];
const send = (s) => (realtime ? process.stdout.write(s) : out.push(s));
const sendHeader = () => rawOnly || send(HEADER + "\n");

sendHeader();
function slot(i) {
  if (HEADER_EVERY_S > 0 && i > 0 && i % (HEADER_EVERY_S * RATE_HZ) === 0) sendHeader();
  const raw = mpuRead(i);
  if (skipEvery > 0 && (i + 1) % skipEvery === 0) {
    counter = (counter + 1) >>> 0; // a slot the sketch could not serve
    return;
  }
  send(rawOnly ? raw.join(" ") + "\n" : formatSample(counter, raw));
  counter = (counter + 1) >>> 0;
}

if (realtime) {
  process.stdin.on("data", (b) => {
    if (b.includes(0x3f)) sendHeader(); // '?'
  });
  process.stdin.on("error", () => {});
  const t0 = performance.now();
  let i = 0;
  const tick = () => {
    while (i < slots && performance.now() - t0 >= (i * 1000) / RATE_HZ) slot(i++);
    if (i < slots) setTimeout(tick, 2);
    else process.exit(0);
  };
  tick();
} else {
  for (let i = 0; i < slots; i++) slot(i);
  process.stdout.write(out.join(""));
}
