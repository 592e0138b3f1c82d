// A minimal Arduino core for building fewimu-line.ino on the host (g++), so that the
// sketch is compiled and run in the tests although no Arduino toolchain is installed:
// Serial writes to stdout, the clock is virtual (it advances only between loop() calls),
// and Wire is an MPU-6050 that plays the raw counts `node firmware/emulate.mjs --raw`
// prints, read from stdin. See host.cpp.
#pragma once
#include <stddef.h>
#include <stdint.h>

uint32_t micros();
uint32_t millis();
void delay(uint32_t ms);

class HostSerial {
 public:
  void begin(uint32_t baud);
  explicit operator bool() const { return true; }
  int available();
  int read();
  size_t print(const char *s);
  size_t print(char c);
  size_t write(const uint8_t *b, size_t n);
};
extern HostSerial Serial;
