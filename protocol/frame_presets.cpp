#include "protocol/frame_presets.hpp"

#include <array>
#include <string>
#include <utility>

namespace gyrogate::protocol {
namespace {

using Role = FrameFieldRole;
using Type = FrameFieldType;

FrameField field(std::string name, Role role, std::size_t offset, Type type, double scale = 1.0,
                 double physical_offset = 0.0) {
  FrameField f;
  f.name = std::move(name);
  f.role = role;
  f.offset = offset;
  f.type = type;
  f.order = FrameByteOrder::kBig;
  f.scale = scale;
  f.physical_offset = physical_offset;
  return f;
}

// A status field whose "all OK" is (status & ok_mask) == ok_value.
FrameField status_field(std::string name, std::size_t offset, Type type, std::uint16_t ok_mask,
                        std::uint16_t ok_value) {
  FrameField f = field(std::move(name), Role::kStatus, offset, type);
  f.status_ok_mask = ok_mask;
  f.status_ok_value = ok_value;
  return f;
}

FrameField counter(std::string name, std::size_t offset, Type type, std::uint64_t modulus) {
  FrameField f = field(std::move(name), Role::kCounter, offset, type);
  f.counter_modulus = modulus;
  return f;
}

constexpr std::array<std::string_view, 3> kPresetNames = {"stim300_rate", "kvh_dsp1760",
                                                          "epson_g370pdf1_burst"};

}  // namespace

FrameLayout stim300_rate_layout() {
  FrameLayout l;
  l.name = "stim300_rate";
  l.sync = {0x90};
  l.length = 18;
  l.fields = {
      field("rate_x", Role::kRateX, 1, Type::kInt24, kStim300RateScaleDpsPerLsb),
      field("rate_y", Role::kRateY, 4, Type::kInt24, kStim300RateScaleDpsPerLsb),
      field("rate_z", Role::kRateZ, 7, Type::kInt24, kStim300RateScaleDpsPerLsb),
      field("gyro_status", Role::kStatus, 10, Type::kUint8),
      counter("counter", 11, Type::kUint8, 256),
      field("latency", Role::kLatency, 12, Type::kUint16),
  };
  l.checksum = {ChecksumKind::kCrc32Mpeg2, /*begin=*/0,          /*end=*/14,
                /*position=*/14,           FrameByteOrder::kBig, /*pad_to_multiple=*/4};
  l.optional_suffix = {0x0D, 0x0A};
  return l;
}

FrameLayout kvh_dsp1760_layout() {
  FrameLayout l;
  l.name = "kvh_dsp1760";
  l.sync = {0xFE, 0x81, 0xFF, 0x55};
  l.length = 36;
  l.fields = {
      field("rate_x", Role::kRateX, 4, Type::kFloat32),
      field("rate_y", Role::kRateY, 8, Type::kFloat32),
      field("rate_z", Role::kRateZ, 12, Type::kFloat32),
      status_field("status", 28, Type::kUint8, /*ok_mask=*/0x03, /*ok_value=*/0x03),
      counter("sequence", 29, Type::kUint8, 128),
      field("temperature", Role::kTemperature, 30, Type::kInt16),
  };
  l.checksum = {ChecksumKind::kCrc32Mpeg2, 0, 32, 32, FrameByteOrder::kBig, 1};
  return l;
}

FrameLayout epson_g370pdf1_burst_layout() {
  FrameLayout l;
  l.name = "epson_g370pdf1_burst";
  l.sync = {0x80};
  l.length = 22;
  l.fields = {
      status_field("nd_flags", 1, Type::kUint16, /*ok_mask=*/0x0001, /*ok_value=*/0),
      field("temperature", Role::kTemperature, 3, Type::kInt16, kEpsonG370Pdf1TempScaleDegCPerLsb,
            kEpsonG370Pdf1TempOffsetDegC),
      field("gyro_x", Role::kRateX, 5, Type::kInt16, kEpsonG370Pdf1GyroScaleDpsPerLsb),
      field("gyro_y", Role::kRateY, 7, Type::kInt16, kEpsonG370Pdf1GyroScaleDpsPerLsb),
      field("gyro_z", Role::kRateZ, 9, Type::kInt16, kEpsonG370Pdf1GyroScaleDpsPerLsb),
      field("accel_x_mg", Role::kOther, 11, Type::kInt16, kEpsonG370Pdf1AccelScaleMgPerLsb),
      field("accel_y_mg", Role::kOther, 13, Type::kInt16, kEpsonG370Pdf1AccelScaleMgPerLsb),
      field("accel_z_mg", Role::kOther, 15, Type::kInt16, kEpsonG370Pdf1AccelScaleMgPerLsb),
      counter("count", 17, Type::kUint16, 65536),
  };
  l.checksum = {ChecksumKind::kSum16BeWords, 1, 19, 19, FrameByteOrder::kBig, 1};
  l.trailer = {0x0D};
  return l;
}

std::span<const std::string_view> frame_preset_names() { return kPresetNames; }

std::optional<FrameLayout> find_frame_preset(std::string_view name, std::string* error) {
  if (name == "stim300_rate") return stim300_rate_layout();
  if (name == "kvh_dsp1760") return kvh_dsp1760_layout();
  if (name == "epson_g370pdf1_burst") return epson_g370pdf1_burst_layout();
  if (error != nullptr) {
    std::string known;
    for (const std::string_view n : kPresetNames) {
      if (!known.empty()) known += ", ";
      known += n;
    }
    *error = "unknown frame preset '" + std::string(name) + "'; known presets: " + known;
  }
  return std::nullopt;
}

}  // namespace gyrogate::protocol
