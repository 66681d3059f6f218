#include "protocol/checksum.hpp"

#include "protocol/crc16_modbus.hpp"

namespace gyrogate::protocol {
namespace {

// Lookup tables, built at compile time (immutable: no global mutable state).
constexpr std::array<std::uint8_t, 256> make_crc8_table(std::uint8_t poly) {
  std::array<std::uint8_t, 256> table{};
  for (unsigned i = 0; i < 256; ++i) {
    auto crc = static_cast<std::uint8_t>(i);
    for (int bit = 0; bit < 8; ++bit) {
      crc = static_cast<std::uint8_t>((crc & 0x80U) ? ((crc << 1) ^ poly) : (crc << 1));
    }
    table[i] = crc;
  }
  return table;
}

constexpr std::array<std::uint16_t, 256> make_crc16_msb_table(std::uint16_t poly) {
  std::array<std::uint16_t, 256> table{};
  for (unsigned i = 0; i < 256; ++i) {
    auto crc = static_cast<std::uint16_t>(i << 8);
    for (int bit = 0; bit < 8; ++bit) {
      crc = static_cast<std::uint16_t>((crc & 0x8000U) ? ((crc << 1) ^ poly) : (crc << 1));
    }
    table[i] = crc;
  }
  return table;
}

constexpr std::array<std::uint32_t, 256> make_crc32_msb_table(std::uint32_t poly) {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t crc = i << 24;
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x80000000U) ? ((crc << 1) ^ poly) : (crc << 1);
    }
    table[i] = crc;
  }
  return table;
}

constexpr auto kCrc8Table = make_crc8_table(0x07);
constexpr auto kCrc16CcittTable = make_crc16_msb_table(0x1021);
constexpr auto kCrc32Mpeg2Table = make_crc32_msb_table(0x04C11DB7);

// Each accumulator takes the bytes of the message and then `zeros` zero bytes.
std::uint32_t sum8(std::span<const std::uint8_t> data) {
  std::uint8_t acc = 0;
  for (const std::uint8_t b : data) acc = static_cast<std::uint8_t>(acc + b);
  return acc;  // zero padding adds nothing
}

std::uint32_t xor8(std::span<const std::uint8_t> data) {
  std::uint8_t acc = 0;
  for (const std::uint8_t b : data) acc ^= b;
  return acc;
}

std::uint32_t crc8(std::span<const std::uint8_t> data, std::size_t zeros) {
  std::uint8_t crc = 0x00;
  for (const std::uint8_t b : data) crc = kCrc8Table[crc ^ b];
  for (std::size_t i = 0; i < zeros; ++i) crc = kCrc8Table[crc];
  return crc;
}

std::uint32_t crc16_ccitt_false(std::span<const std::uint8_t> data, std::size_t zeros) {
  std::uint16_t crc = 0xFFFF;
  const auto step = [&crc](std::uint8_t b) {
    crc = static_cast<std::uint16_t>((crc << 8) ^ kCrc16CcittTable[((crc >> 8) ^ b) & 0xFFU]);
  };
  for (const std::uint8_t b : data) step(b);
  for (std::size_t i = 0; i < zeros; ++i) step(0);
  return crc;
}

std::uint32_t crc16_modbus(std::span<const std::uint8_t> data, std::size_t zeros) {
  std::uint16_t crc = kCrc16ModbusInit;
  const auto step = [&crc](std::uint8_t b) { crc = crc16_modbus_step(crc, b); };
  for (const std::uint8_t b : data) step(b);
  for (std::size_t i = 0; i < zeros; ++i) step(0);
  return crc;
}

std::uint32_t crc32_mpeg2(std::span<const std::uint8_t> data, std::size_t zeros) {
  std::uint32_t crc = 0xFFFFFFFFU;
  const auto step = [&crc](std::uint8_t b) {
    crc = (crc << 8) ^ kCrc32Mpeg2Table[((crc >> 24) ^ b) & 0xFFU];
  };
  for (const std::uint8_t b : data) step(b);
  for (std::size_t i = 0; i < zeros; ++i) step(0);
  return crc;
}

std::uint32_t sum16_be_words(std::span<const std::uint8_t> data) {
  std::uint32_t acc = 0;
  std::size_t i = 0;
  for (; i + 1 < data.size(); i += 2) {
    acc += (static_cast<std::uint32_t>(data[i]) << 8) | data[i + 1];
  }
  if (i < data.size()) acc += static_cast<std::uint32_t>(data[i]) << 8;  // odd last byte
  return acc & 0xFFFFU;  // zero padding adds nothing
}

}  // namespace

std::string_view to_string(ChecksumKind kind) {
  switch (kind) {
    case ChecksumKind::kNone:
      return "none";
    case ChecksumKind::kSum8:
      return "sum8";
    case ChecksumKind::kXor8:
      return "xor8";
    case ChecksumKind::kCrc8:
      return "crc8";
    case ChecksumKind::kCrc16CcittFalse:
      return "crc16_ccitt";
    case ChecksumKind::kCrc16Modbus:
      return "crc16_modbus";
    case ChecksumKind::kCrc32Mpeg2:
      return "crc32_mpeg2";
    case ChecksumKind::kSum16BeWords:
      return "sum16_be";
  }
  return "?";
}

bool parse_checksum_kind(std::string_view name, ChecksumKind* kind) {
  for (const ChecksumKind k : kAllChecksumKinds) {
    if (name == to_string(k)) {
      *kind = k;
      return true;
    }
  }
  if (name == "crc8_smbus") {
    *kind = ChecksumKind::kCrc8;
    return true;
  }
  if (name == "crc16_ccitt_false") {
    *kind = ChecksumKind::kCrc16CcittFalse;
    return true;
  }
  return false;
}

std::string checksum_kind_names() {
  std::string names;
  for (const ChecksumKind k : kAllChecksumKinds) {
    if (!names.empty()) names += ", ";
    names += to_string(k);
  }
  return names;
}

std::size_t checksum_width_bytes(ChecksumKind kind) {
  switch (kind) {
    case ChecksumKind::kNone:
      return 0;
    case ChecksumKind::kSum8:
    case ChecksumKind::kXor8:
    case ChecksumKind::kCrc8:
      return 1;
    case ChecksumKind::kCrc16CcittFalse:
    case ChecksumKind::kCrc16Modbus:
    case ChecksumKind::kSum16BeWords:
      return 2;
    case ChecksumKind::kCrc32Mpeg2:
      return 4;
  }
  return 0;
}

std::uint32_t compute_checksum(ChecksumKind kind, std::span<const std::uint8_t> data,
                               std::size_t pad_to_multiple) {
  const std::size_t zeros =
      pad_to_multiple > 1 ? (pad_to_multiple - data.size() % pad_to_multiple) % pad_to_multiple : 0;
  switch (kind) {
    case ChecksumKind::kNone:
      return 0;
    case ChecksumKind::kSum8:
      return sum8(data);
    case ChecksumKind::kXor8:
      return xor8(data);
    case ChecksumKind::kCrc8:
      return crc8(data, zeros);
    case ChecksumKind::kCrc16CcittFalse:
      return crc16_ccitt_false(data, zeros);
    case ChecksumKind::kCrc16Modbus:
      return crc16_modbus(data, zeros);
    case ChecksumKind::kCrc32Mpeg2:
      return crc32_mpeg2(data, zeros);
    case ChecksumKind::kSum16BeWords:
      return sum16_be_words(data);
  }
  return 0;
}

}  // namespace gyrogate::protocol
