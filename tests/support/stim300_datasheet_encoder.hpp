// The tests' own STIM300 datagram writer, from the datasheet's description of normal mode and
// nothing in protocol/ (neither the frame encoder nor protocol/stim300_datagram.hpp): the
// identifier, then the blocks in the order gyro, accelerometer, inclinometer (X, Y, Z as 24-bit
// two's complement big-endian, then a status byte), then one temperature block per sensor
// present, same order (X, Y, Z as 16-bit two's complement big-endian, 2^-8 degC, then a status
// byte), counter (1 byte), latency (2 bytes, us), CRC-32 (poly 0x04C11DB7, init 0xFFFFFFFF, MSB
// first, no final XOR, computed bit by bit over the datagram and zero dummy bytes up to a
// multiple of 4), optionally CR LF.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace gyrogate::testing {

struct Stim300DatasheetSample {
  std::array<double, 3> rate_dps{};  // 2^-14 deg/s per LSB
  std::array<double, 3> acc_g{};     // 2^-19 g per LSB (10 g part)
  std::array<double, 3> incl_g{};    // 2^-22 g per LSB
  std::array<double, 3> gyro_temp_degC{};
  std::array<double, 3> acc_temp_degC{};
  std::array<double, 3> incl_temp_degC{};
  // Status bytes: gyro, acc, incl, gyro temp, acc temp, incl temp (0 = OK).
  std::array<std::uint8_t, 6> status{};
  std::uint8_t counter = 0;
  std::uint16_t latency_us = 0;
};

class Stim300DatasheetEncoder {
 public:
  // identifier: 0x90-0x94, 0xA5-0xA7 (revision D and later identifiers).
  explicit Stim300DatasheetEncoder(std::uint8_t identifier, bool cr_lf = false)
      : id_(identifier), cr_lf_(cr_lf) {
    switch (identifier) {
      case 0x91:
        acc_ = true;
        break;
      case 0x92:
        incl_ = true;
        break;
      case 0x93:
        acc_ = incl_ = true;
        break;
      case 0x94:
        temp_ = true;
        break;
      case 0xA5:
        acc_ = temp_ = true;
        break;
      case 0xA6:
        incl_ = temp_ = true;
        break;
      case 0xA7:
        acc_ = incl_ = temp_ = true;
        break;
      default:
        break;  // 0x90: rates only
    }
  }

  void append(const Stim300DatasheetSample& s, std::vector<std::uint8_t>& out) const {
    std::vector<std::uint8_t> d;
    d.push_back(id_);
    block24(d, s.rate_dps, 16384.0, s.status[0]);
    if (acc_) block24(d, s.acc_g, 524288.0, s.status[1]);
    if (incl_) block24(d, s.incl_g, 4194304.0, s.status[2]);
    if (temp_) {
      block16(d, s.gyro_temp_degC, s.status[3]);
      if (acc_) block16(d, s.acc_temp_degC, s.status[4]);
      if (incl_) block16(d, s.incl_temp_degC, s.status[5]);
    }
    d.push_back(s.counter);
    d.push_back(static_cast<std::uint8_t>(s.latency_us >> 8));
    d.push_back(static_cast<std::uint8_t>(s.latency_us));
    std::vector<std::uint8_t> padded = d;
    while (padded.size() % 4 != 0) padded.push_back(0);
    const std::uint32_t crc = crc32_bitwise(padded);
    for (int shift = 24; shift >= 0; shift -= 8)
      d.push_back(static_cast<std::uint8_t>(crc >> shift));
    out.insert(out.end(), d.begin(), d.end());
    if (cr_lf_) {
      out.push_back(0x0D);
      out.push_back(0x0A);
    }
  }

  static std::uint32_t crc32_bitwise(const std::vector<std::uint8_t>& data) {
    std::uint32_t crc = 0xFFFFFFFFU;
    for (const std::uint8_t b : data) {
      crc ^= static_cast<std::uint32_t>(b) << 24;
      for (int bit = 0; bit < 8; ++bit) {
        crc = (crc & 0x80000000U) != 0 ? (crc << 1) ^ 0x04C11DB7U : crc << 1;
      }
    }
    return crc;
  }

 private:
  static void block24(std::vector<std::uint8_t>& d, const std::array<double, 3>& v,
                      double lsb_per_unit, std::uint8_t status) {
    for (const double x : v) {
      const auto raw = static_cast<std::int32_t>(std::lround(x * lsb_per_unit));
      const auto u = static_cast<std::uint32_t>(raw);
      d.push_back(static_cast<std::uint8_t>(u >> 16));
      d.push_back(static_cast<std::uint8_t>(u >> 8));
      d.push_back(static_cast<std::uint8_t>(u));
    }
    d.push_back(status);
  }
  static void block16(std::vector<std::uint8_t>& d, const std::array<double, 3>& v,
                      std::uint8_t status) {
    for (const double x : v) {
      const auto raw = static_cast<std::int16_t>(std::lround(x * 256.0));
      const auto u = static_cast<std::uint16_t>(raw);
      d.push_back(static_cast<std::uint8_t>(u >> 8));
      d.push_back(static_cast<std::uint8_t>(u));
    }
    d.push_back(status);
  }

  std::uint8_t id_;
  bool cr_lf_;
  bool acc_ = false;
  bool incl_ = false;
  bool temp_ = false;
};

}  // namespace gyrogate::testing
