// The worst-case time a CAN frame occupies the bus, and the load of a set of periodic frames.
//
// Bits per frame, with the worst case of bit stuffing (a stuff bit after every 4 bits once the
// first 5 equal bits are out, i.e. at most floor((stuffed - 1) / 4) stuff bits over the
// `stuffed` bits from start of frame to the end of the CRC of a classic frame), and the 13 bits
// that are never stuffed (CRC delimiter, ACK slot, ACK delimiter, 7 of end of frame and the 3 of
// the interframe space):
//
//   classic, 11-bit id:  34 + 8n stuffed bits -> 47 + 8n + floor((33 + 8n) / 4)
//                        (n = 8: 111 + 24 = 135 bits; n = 0: 47 + 8 = 55 bits)
//   classic, 29-bit id:  54 + 8n stuffed bits -> 67 + 8n + floor((53 + 8n) / 4)
//                        (n = 8: 131 + 29 = 160 bits)
//   CAN FD (ISO 11898-1:2015): an arbitration phase at the nominal bit rate, SOF, id, RRS, IDE,
//   FDF, res, BRS (17 bits with an 11-bit id; 36 with a 29-bit id: SRR, IDE and the 18 id
//   extension bits), then a data phase (at the data bit rate when BRS is set) of ESI and DLC
//   (5 bits), the data (8n), the stuff count (4 bits), the CRC (17 bits for n <= 16, 21 above)
//   and its fixed stuff bits (one every 4 bits of stuff count and CRC: 6, or 7 with CRC-21), and
//   the 13 unstuffed bits of the classic frame at the nominal rate. Dynamic stuffing covers SOF
//   to the last data bit, L = arbitration + 5 + 8n bits: floor((L - 1) / 4) stuff bits, of which
//   floor((arbitration - 1) / 4) fall in the arbitration phase and the rest in the data phase.
//   (n = 8, 11-bit id: 17 + 4 + 13 = 34 nominal bits, 5 + 64 + 27 + 17 = 113 data-phase bits.)
//
// The error frames, overload frames and retransmissions of a disturbed bus are not counted:
// the figures are those of a healthy bus.
//
// Plain values and pure functions; callable from any thread.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

namespace gyrogate::protocol {

// What the bit count of a frame depends on.
struct CanFrameShape {
  std::uint8_t data_bytes = 8;   // 0..8 (classic) or a CAN FD length up to 64
  bool extended_id = false;      // 29-bit id
  bool fd = false;               // a CAN FD frame
  bool bit_rate_switch = false;  // FD only: the data phase at the data bit rate

  friend bool operator==(const CanFrameShape&, const CanFrameShape&) = default;
};

// The bits of one frame at each bit rate, worst-case stuffing included (see above). A classic
// frame has only nominal bits; a CAN FD frame has data-phase bits too, which run at the nominal
// rate as well when bit_rate_switch is off.
struct CanFrameBits {
  std::uint32_t nominal_bits = 0;
  std::uint32_t data_phase_bits = 0;
  // The same frame without any stuff bit (the best case), for a range in the log.
  std::uint32_t unstuffed_bits = 0;

  [[nodiscard]] std::uint32_t total() const { return nominal_bits + data_phase_bits; }
};

[[nodiscard]] CanFrameBits worst_case_frame_bits(const CanFrameShape& shape);

// Seconds one frame occupies the bus at the worst case: nominal bits / nominal_bps plus
// data-phase bits / (data_bps if the frame switches bit rate and data_bps > 0, else
// nominal_bps). nominal_bps must be > 0.
[[nodiscard]] double worst_case_frame_time_s(const CanFrameShape& shape, std::uint32_t nominal_bps,
                                             std::uint32_t data_bps);

// One kind of frame of a node's traffic: its shape and how many go out per second.
struct CanTrafficItem {
  std::string_view name;  // e.g. "rate", "rate_z", "aux", "heartbeat" (static strings)
  CanFrameShape shape;
  double frames_per_s = 0.0;
};

struct CanBusLoad {
  double frames_per_s = 0.0;
  double worst_bits_per_s = 0.0;      // frames/s x worst-case bits (all phases)
  double unstuffed_bits_per_s = 0.0;  // frames/s x bits without stuffing
  // Fraction of the bus's time the traffic occupies at the worst case (1.0 = 100 %); 0 when
  // nominal_bps is 0 (unknown).
  double load = 0.0;
};

// The sum over `traffic`; load needs nominal_bps > 0 (else 0).
[[nodiscard]] CanBusLoad can_bus_load(std::span<const CanTrafficItem> traffic,
                                      std::uint32_t nominal_bps, std::uint32_t data_bps);

}  // namespace gyrogate::protocol
