// fewimu-line: an MPU-6050 (GY-521 breakout) speaking the fewimu line protocol v1
// (docs/sensors.md) over the USB serial port, for any Arduino board with Wire (Uno, Nano,
// Mega, Leonardo, Zero, ESP32, ESP8266, RP2040, ...). No library: the MPU-6050's registers
// are read directly.
//
//   wiring: VCC -> 3V3 or 5V (the GY-521 has a regulator), GND -> GND, SDA -> SDA, SCL -> SCL
//           (Uno/Nano: A4/A5; ESP32: GPIO 21/22), AD0 open or to GND (address 0x68)
//   serial: 115200 baud, 8N1
//
// What it sends: the header line at start, every HEADER_EVERY_S seconds (a host that
// connects later learns the format) and whenever the host sends '?'; then one CSV line
// per sample at RATE_HZ, scheduled on micros():
//
//   #fewimu-line 1 rate_hz=100 format=csv sensors=imu0 channels=counter,acc_x,... checksum=xor ...
//   imu0,0,0.00049,0.00000,0.99976,-0.061,-0.015,0.000*5B
//
// Accelerations are in g (acc_unit=g), angular velocities in deg/s (gyr_unit=deg/s); the
// decoder converts them to m/s^2 and rad/s. Numbers are formatted with integer arithmetic
// only (no float printing: AVR's double is 32-bit and Print::printFloat rounds on it), so
// the output is the same on every board and firmware/emulate.mjs reproduces it exactly.
// The counter is 32-bit and counts sample slots: after a short stall (the header's write
// blocks for ~17 ms at 115200 baud) the missed slots are served back to back; a slot lost
// to a longer stall (over MAX_CATCH_UP periods) or a failed I2C read is skipped, and the
// host counts it as a dropped packet.
//
// Keep firmware/emulate.mjs a line-for-line transcription of formatSample() and the
// header: crates/sensors/tests/firmware.rs decodes the emulator's output, and builds this
// sketch for the host (g++ and the minimal core in firmware/host/, fed the emulator's raw
// counts) to check that it prints exactly the emulator's bytes.

#include <Wire.h>

// ---- settings ---------------------------------------------------------------------------
const uint32_t BAUD = 115200;        // 100 Hz x ~55 bytes = 5.5 kB/s; 115200 baud carries 11.5
const uint32_t RATE_HZ = 100;        // must match rate_hz in HEADER
const uint32_t HEADER_EVERY_S = 10;  // 0: only at start and on '?'
const uint8_t MPU_ADDR = 0x68;       // 0x69 with AD0 high

// The header (one line, no spaces inside a value). counter_mod=2^32: the counter is a
// uint32_t and wraps there; the decoder continues it past the wrap.
const char HEADER[] =
    "#fewimu-line 1 rate_hz=100 format=csv sensors=imu0"
    " channels=counter,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z"
    " acc_unit=g gyr_unit=deg/s counter_mod=4294967296 checksum=xor device=MPU-6050";

// Scale factors: ACCEL_CONFIG = 0x10 (+-8 g, 4096 LSB/g) and GYRO_CONFIG = 0x08
// (+-500 deg/s, 65.5 LSB/(deg/s)).
//   g       = raw / 4096  -> printed with 5 decimals: raw * 100000 / 4096 = raw * 3125 / 128
//   deg/s   = raw / 65.5  -> printed with 3 decimals: raw * 1000 / 65.5 = raw * 2000 / 131
const int32_t ACC_NUM = 3125, ACC_DEN = 128, ACC_DECIMALS = 5;
const int32_t GYR_NUM = 2000, GYR_DEN = 131, GYR_DECIMALS = 3;

// ---- MPU-6050 ---------------------------------------------------------------------------
const uint8_t REG_SMPLRT_DIV = 0x19, REG_CONFIG = 0x1A, REG_GYRO_CONFIG = 0x1B,
              REG_ACCEL_CONFIG = 0x1C, REG_ACCEL_XOUT_H = 0x3B, REG_PWR_MGMT_1 = 0x6B,
              REG_WHO_AM_I = 0x75;

static void writeReg(uint8_t reg, uint8_t value) {
  Wire.beginTransmission(MPU_ADDR);
  Wire.write(reg);
  Wire.write(value);
  Wire.endTransmission();
}

static bool mpuBegin() {
  Wire.beginTransmission(MPU_ADDR);
  Wire.write(REG_WHO_AM_I);
  if (Wire.endTransmission(false) != 0) return false;
  if (Wire.requestFrom(MPU_ADDR, (uint8_t)1) != 1) return false;
  uint8_t who = (uint8_t)Wire.read();
  if (who != 0x68 && who != 0x70 && who != 0x72) return false;  // MPU-6050 / 6500 / 9250 clones
  writeReg(REG_PWR_MGMT_1, 0x01);    // wake up, clock from the X gyro's PLL
  delay(100);
  writeReg(REG_CONFIG, 0x03);        // DLPF 44 Hz (acc) / 42 Hz (gyro): below 100 Hz / 2
  writeReg(REG_SMPLRT_DIV, 0x00);    // internal rate 1 kHz; the sketch samples at RATE_HZ
  writeReg(REG_GYRO_CONFIG, 0x08);   // +-500 deg/s
  writeReg(REG_ACCEL_CONFIG, 0x10);  // +-8 g
  return true;
}

// ax, ay, az, gx, gy, gz in raw counts (the temperature in between is skipped).
static bool mpuRead(int16_t raw[6]) {
  Wire.beginTransmission(MPU_ADDR);
  Wire.write(REG_ACCEL_XOUT_H);
  if (Wire.endTransmission(false) != 0) return false;
  if (Wire.requestFrom(MPU_ADDR, (uint8_t)14) != 14) return false;
  uint8_t b[14];
  for (uint8_t i = 0; i < 14; i++) b[i] = (uint8_t)Wire.read();
  for (uint8_t i = 0; i < 3; i++) raw[i] = (int16_t)(((uint16_t)b[2 * i] << 8) | b[2 * i + 1]);
  for (uint8_t i = 0; i < 3; i++) raw[3 + i] = (int16_t)(((uint16_t)b[8 + 2 * i] << 8) | b[9 + 2 * i]);
  return true;
}

// ---- line formatting (transcribed in firmware/emulate.mjs) ------------------------------
static char line[96];
static uint8_t len;

static void put(char c) {
  if (len < sizeof(line) - 1) line[len++] = c;
}

static void putUnsigned(uint32_t v) {
  char d[10];
  uint8_t n = 0;
  do {
    d[n++] = (char)('0' + v % 10);
    v /= 10;
  } while (v > 0);
  while (n > 0) put(d[--n]);
}

// round(n / d) with halves away from zero; n, d > 0 fit in int32.
static int32_t divRound(int32_t n, int32_t d) {
  return n >= 0 ? (n + d / 2) / d : -((-n + d / 2) / d);
}

// raw * num / den as a decimal with `decimals` digits after the point.
static void putFixed(int16_t raw, int32_t num, int32_t den, uint8_t decimals) {
  int32_t scaled = divRound((int32_t)raw * num, den);
  uint32_t mag = scaled < 0 ? (uint32_t)(-scaled) : (uint32_t)scaled;
  uint32_t unit = 1;
  for (uint8_t i = 0; i < decimals; i++) unit *= 10;
  if (scaled < 0) put('-');
  putUnsigned(mag / unit);
  put('.');
  uint32_t frac = mag % unit;
  for (uint32_t p = unit / 10; p > 0; p /= 10) put((char)('0' + (frac / p) % 10));
}

static const char HEX_DIGITS[] = "0123456789ABCDEF";

static void formatSample(uint32_t counter, const int16_t raw[6]) {
  len = 0;
  const char *id = "imu0";
  while (*id) put(*id++);
  put(',');
  putUnsigned(counter);
  for (uint8_t i = 0; i < 3; i++) {
    put(',');
    putFixed(raw[i], ACC_NUM, ACC_DEN, ACC_DECIMALS);
  }
  for (uint8_t i = 3; i < 6; i++) {
    put(',');
    putFixed(raw[i], GYR_NUM, GYR_DEN, GYR_DECIMALS);
  }
  uint8_t x = 0;
  for (uint8_t i = 0; i < len; i++) x ^= (uint8_t)line[i];
  put('*');
  put(HEX_DIGITS[x >> 4]);
  put(HEX_DIGITS[x & 15]);
  put('\n');
}

// ---- main loop --------------------------------------------------------------------------
const uint32_t PERIOD_US = 1000000UL / RATE_HZ;
const uint32_t MAX_CATCH_UP = 10;  // periods
static uint32_t nextUs, counter, lastHeaderMs;
static bool ok;

static void sendHeader() {
  Serial.print(HEADER);
  Serial.print('\n');
  lastHeaderMs = millis();
}

void setup() {
  Serial.begin(BAUD);
  uint32_t t0 = millis();
  while (!Serial && millis() - t0 < 2000) {}  // native-USB boards: wait a little for the host
  Wire.begin();
  Wire.setClock(400000);
  ok = mpuBegin();
  sendHeader();
  if (!ok) Serial.print("# MPU-6050 not found at 0x68: check the wiring\n");  // a comment line
  nextUs = micros();
}

void loop() {
  while (Serial.available() > 0) {
    if (Serial.read() == '?') sendHeader();
  }
  if (HEADER_EVERY_S > 0 && millis() - lastHeaderMs >= HEADER_EVERY_S * 1000UL) sendHeader();

  uint32_t now = micros();
  if ((int32_t)(now - nextUs) < 0) return;  // not time yet (wraps of micros() are fine)
  // Behind by a few periods (the header's write blocked): serve the slots back to back
  // until caught up. Behind by more (a stalled host): skip the missed slots; their counter
  // values are never sent and the host counts them as dropped packets.
  uint32_t late = (now - nextUs) / PERIOD_US;
  if (late > MAX_CATCH_UP) {
    counter += late;
    nextUs += late * PERIOD_US;
  }
  nextUs += PERIOD_US;

  int16_t raw[6];
  if (!ok || !mpuRead(raw)) {
    counter++;  // a slot without a reading: a dropped packet for the host
    return;
  }
  formatSample(counter, raw);
  Serial.write((const uint8_t *)line, len);
  counter++;
}
