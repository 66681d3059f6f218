#include "protocol/can_bus_load.hpp"

namespace gyrogate::protocol {

namespace {

constexpr std::uint32_t kUnstuffedTailBits = 13;  // CRC delimiter, ACK, ACK delimiter, EOF, IFS

std::uint32_t stuff_bits(std::uint32_t stuffed) { return stuffed == 0 ? 0 : (stuffed - 1) / 4; }

}  // namespace

CanFrameBits worst_case_frame_bits(const CanFrameShape& shape) {
  const std::uint32_t data = 8U * shape.data_bytes;
  CanFrameBits b;
  if (!shape.fd) {
    // SOF 1, id 11 (29-bit: 11 + SRR + IDE + 18), RTR 1, IDE/r1 1 (29-bit: r1), r0 1, DLC 4,
    // data, CRC 15.
    const std::uint32_t stuffed = (shape.extended_id ? 54U : 34U) + data;
    b.nominal_bits = stuffed + stuff_bits(stuffed) + kUnstuffedTailBits;
    b.unstuffed_bits = stuffed + kUnstuffedTailBits;
    return b;
  }
  const std::uint32_t arbitration = shape.extended_id ? 36U : 17U;
  const std::uint32_t control = 5;  // ESI, DLC
  const std::uint32_t crc_part = shape.data_bytes > 16 ? 4U + 21U + 7U : 4U + 17U + 6U;
  const std::uint32_t stuffed = arbitration + control + data;
  const std::uint32_t stuff_all = stuff_bits(stuffed);
  const std::uint32_t stuff_arbitration = stuff_bits(arbitration);
  b.nominal_bits = arbitration + stuff_arbitration + kUnstuffedTailBits;
  b.data_phase_bits = control + data + (stuff_all - stuff_arbitration) + crc_part;
  b.unstuffed_bits = arbitration + control + data + crc_part + kUnstuffedTailBits;
  return b;
}

double worst_case_frame_time_s(const CanFrameShape& shape, std::uint32_t nominal_bps,
                               std::uint32_t data_bps) {
  const CanFrameBits b = worst_case_frame_bits(shape);
  const double nominal = static_cast<double>(nominal_bps);
  const double data =
      shape.fd && shape.bit_rate_switch && data_bps > 0 ? static_cast<double>(data_bps) : nominal;
  return b.nominal_bits / nominal + b.data_phase_bits / data;
}

CanBusLoad can_bus_load(std::span<const CanTrafficItem> traffic, std::uint32_t nominal_bps,
                        std::uint32_t data_bps) {
  CanBusLoad load;
  for (const CanTrafficItem& t : traffic) {
    const CanFrameBits b = worst_case_frame_bits(t.shape);
    load.frames_per_s += t.frames_per_s;
    load.worst_bits_per_s += t.frames_per_s * b.total();
    load.unstuffed_bits_per_s += t.frames_per_s * b.unstuffed_bits;
    if (nominal_bps > 0) {
      load.load += t.frames_per_s * worst_case_frame_time_s(t.shape, nominal_bps, data_bps);
    }
  }
  return load;
}

}  // namespace gyrogate::protocol
