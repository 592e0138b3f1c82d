// The host build's core (see Arduino.h): runs setup() once, then loop() with the virtual
// clock advancing 50 us between calls, until the raw counts on stdin run out.
//
//   g++ -std=c++17 -I firmware/host -include Arduino.h -x c++ firmware/fewimu-line/fewimu-line.ino
//       -x none firmware/host/host.cpp -o fewimu-line-host      (one command)
//   node firmware/emulate.mjs --raw | ./fewimu-line-host > out.txt
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "Arduino.h"
#include "Wire.h"

void setup();
void loop();

static uint64_t clockUs = 0;
uint32_t micros() { return (uint32_t)clockUs; }
uint32_t millis() { return (uint32_t)(clockUs / 1000); }
void delay(uint32_t ms) { clockUs += (uint64_t)ms * 1000; }

HostSerial Serial;
void HostSerial::begin(uint32_t) {}
int HostSerial::available() { return 0; }
int HostSerial::read() { return -1; }
size_t HostSerial::print(const char *s) { return fwrite(s, 1, strlen(s), stdout); }
size_t HostSerial::print(char c) { return fwrite(&c, 1, 1, stdout); }
size_t HostSerial::write(const uint8_t *b, size_t n) { return fwrite(b, 1, n, stdout); }

// The MPU-6050: the register pointer, then reads from it.
HostWire Wire;
static uint8_t reg, out[14], outLen, outPos;
static bool pointerNext;
void HostWire::begin() {}
void HostWire::setClock(uint32_t) {}
void HostWire::beginTransmission(uint8_t) { pointerNext = true; }
size_t HostWire::write(uint8_t b) {
  if (pointerNext) reg = b;  // the register; a second byte would be its value
  pointerNext = false;
  return 1;
}
uint8_t HostWire::endTransmission(bool) { return 0; }
uint8_t HostWire::requestFrom(uint8_t, uint8_t n) {
  outPos = 0;
  if (reg == 0x75 && n == 1) {  // WHO_AM_I
    out[0] = 0x68;
    return outLen = 1;
  }
  if (reg == 0x3B && n == 14) {  // ACCEL_XOUT_H: ax ay az temp gx gy gz
    long v[6];
    if (scanf("%ld %ld %ld %ld %ld %ld", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5]) != 6) {
      fflush(stdout);
      exit(0);  // the recording ended
    }
    int16_t w[7] = {(int16_t)v[0], (int16_t)v[1], (int16_t)v[2], 0, (int16_t)v[3], (int16_t)v[4], (int16_t)v[5]};
    for (int i = 0; i < 7; i++) {
      out[2 * i] = (uint8_t)((uint16_t)w[i] >> 8);
      out[2 * i + 1] = (uint8_t)w[i];
    }
    return outLen = 14;
  }
  return outLen = 0;
}
int HostWire::read() { return outPos < outLen ? out[outPos++] : -1; }

int main() {
  setup();
  for (;;) {
    loop();
    clockUs += 50;
  }
}
