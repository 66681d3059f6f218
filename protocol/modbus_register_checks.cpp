// The checks of a Modbus request against the register map: a read's count and addresses
// (validate_read), a holding write's count, addresses, lock and values (validate_holding_write),
// and the cross-field rules of the holding values (validate_holding_values);
// protocol/modbus_register_map.hpp.
#include <algorithm>
#include <array>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "protocol/can_layout.hpp"
#include "protocol/modbus_holding_entries.hpp"
#include "protocol/modbus_register_map.hpp"

namespace gyrogate::protocol {
namespace {

using modbus_map::hex_text;
using modbus_map::HoldingEntry;
using modbus_map::kU16Max;
using modbus_map::number_text;
using modbus_map::range_text;
using Type = ModbusRegisterType;

std::string holding_label(const ModbusRegister& r) {
  return "holding register " + std::to_string(r.address) + " (" + std::string(r.name) + ")";
}

ModbusRejection reject(ModbusExceptionCode code, std::string reason) {
  return ModbusRejection{code, std::move(reason)};
}

}  // namespace

std::optional<std::string> validate_holding_values(const ModbusHoldingValues& v) {
  auto bad = [](std::string_view name, std::int64_t value, std::int64_t min, std::int64_t max,
                bool as_hex) {
    return std::string(name) + ": " + number_text(value, as_hex) + " is out of range " +
           range_text(min, max, as_hex);
  };
  if (v.can_mode > 3) return bad("can_mode", v.can_mode, 0, 3, false);
  if (v.node_id < 1 || v.node_id > 127) return bad("node_id", v.node_id, 1, 127, false);
  if (v.bias_capture_s < 1 || v.bias_capture_s > 60) {
    return bad("bias_capture_s", v.bias_capture_s, 1, 60, false);
  }
  if (v.decimation < 1) return bad("decimation", v.decimation, 1, kU16Max, false);
  if (v.unit_id < 1 || v.unit_id > 247) return bad("unit_id", v.unit_id, 1, 247, false);
  if (v.bias_trim_x_lsb < -kModbusInt16Max) {
    return bad("bias_trim_x_dps", v.bias_trim_x_lsb, -kModbusInt16Max, kModbusInt16Max, false);
  }
  if (v.bias_trim_y_lsb < -kModbusInt16Max) {
    return bad("bias_trim_y_dps", v.bias_trim_y_lsb, -kModbusInt16Max, kModbusInt16Max, false);
  }
  if (v.bias_trim_z_lsb < -kModbusInt16Max) {
    return bad("bias_trim_z_dps", v.bias_trim_z_lsb, -kModbusInt16Max, kModbusInt16Max, false);
  }
  const std::int64_t id_max = v.extended_ids ? kCanMaxExtendedId : kCanMaxStandardId;
  const std::array<std::pair<std::string_view, std::uint32_t>, 6> ids = {{
      {"rate_id", v.rate_id},
      {"rate_z_id", v.rate_z_id},
      {"aux_id", v.aux_id},
      {"heartbeat_id", v.heartbeat_id},
      {"error_id", v.error_id},
      {"diagnostic_id", v.diagnostic_id},
  }};
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i].second > id_max) {
      return bad(ids[i].first, ids[i].second, 0, id_max, true) +
             (v.extended_ids ? "" : " (extended_ids is 0)");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (ids[j].second == ids[i].second) {
        return std::string(ids[i].first) + ": " + hex_text(ids[i].second) + " is already used by " +
               std::string(ids[j].first);
      }
    }
  }
  if (v.sync_id > kCanMaxStandardId) {
    return bad("sync_id", v.sync_id, 0, kCanMaxStandardId, true);
  }
  if (!v.extended_ids) {
    for (const auto& [name, id] : ids) {
      if (id == v.sync_id)
        return std::string(name) + ": " + hex_text(id) + " is the SYNC id (sync_id)";
    }
  }
  return std::nullopt;
}

ModbusWriteResult validate_holding_write(const ModbusHoldingValues& current, std::uint16_t address,
                                         std::span<const std::uint16_t> values,
                                         const ModbusUnlock& unlock,
                                         ModbusUnlock::Clock::time_point now) {
  using Code = ModbusExceptionCode;
  // 1. Quantity.
  if (values.empty() || values.size() > kModbusMaxWriteRegisters) {
    return reject(Code::kIllegalDataValue, "a write of " + std::to_string(values.size()) +
                                               " registers (1 to " +
                                               std::to_string(kModbusMaxWriteRegisters) + ")");
  }
  // 2. Addresses: inside the table, no 32-bit register by halves.
  const std::uint32_t begin = address;
  const std::uint32_t end = begin + static_cast<std::uint32_t>(values.size());
  if (end > kModbusHoldingRegisterCount) {
    const std::uint32_t first_bad = std::max<std::uint32_t>(begin, kModbusHoldingRegisterCount);
    return reject(Code::kIllegalDataAddress, "holding register " + std::to_string(first_bad) +
                                                 " does not exist (holding registers are 0 to " +
                                                 std::to_string(kModbusHoldingRegisterCount - 1) +
                                                 ")");
  }
  for (const std::uint32_t edge : {begin, end}) {
    const HoldingEntry* e = modbus_map::holding_entry_at(edge);
    if (e != nullptr && e->reg.address != edge) {
      return reject(Code::kIllegalDataAddress,
                    "the write " + std::to_string(begin) + ".." + std::to_string(end - 1) +
                        " splits " + holding_label(e->reg) + ", registers " +
                        std::to_string(e->reg.address) + ".." +
                        std::to_string(e->reg.address + e->reg.count - 1) +
                        "; write both halves in one request");
    }
  }
  // 3. The unlock register first, then the lock.
  ModbusUnlock unlock_after = unlock;
  if (begin == kModbusHoldingUnlock) unlock_after.write(values[0], now);
  const bool touches_configuration = end > kModbusHoldingUnlock + 1U;
  if (touches_configuration && !unlock_after.is_unlocked(now)) {
    return reject(Code::kIllegalFunction, "configuration writes are locked: write " +
                                              hex_text(kModbusUnlockKey) + " to holding register " +
                                              std::to_string(kModbusHoldingUnlock) +
                                              " (unlock) first");
  }
  // 4. Values: each register's range, then the cross-field rules on the result.
  ModbusWriteAccepted accepted{current, ModbusCommand::kNone, unlock_after};
  for (const HoldingEntry& e : modbus_map::holding_entries()) {
    if (e.reg.address < begin || e.reg.address >= end) continue;
    if (e.reg.address == kModbusHoldingUnlock) continue;
    const std::size_t i = e.reg.address - begin;
    std::int64_t raw = 0;
    switch (e.reg.type) {
      case Type::kUint32:
        raw = decode_modbus_uint32(values[i], values[i + 1], current.word_order);
        break;
      case Type::kInt16:
        raw = static_cast<std::int16_t>(values[i]);
        break;
      default:
        raw = values[i];
        break;
    }
    if (raw < e.reg.min || raw > e.reg.max) {
      return reject(Code::kIllegalDataValue, holding_label(e.reg) + ": " +
                                                 number_text(raw, e.reg.hex) + " is out of range " +
                                                 range_text(e.reg.min, e.reg.max, e.reg.hex));
    }
    if (e.reg.address == kModbusHoldingCommand) {
      accepted.command = static_cast<ModbusCommand>(raw);
    } else {
      e.set(accepted.values, raw);
    }
  }
  if (std::optional<std::string> why = validate_holding_values(accepted.values)) {
    return reject(Code::kIllegalDataValue, "holding registers: " + *why);
  }
  return accepted;
}

std::optional<ModbusRejection> validate_read(ModbusTable table, std::uint16_t address,
                                             std::uint16_t count) {
  const bool input = table == ModbusTable::kInputRegisters;
  const std::uint32_t size = input ? kModbusInputRegisterCount : kModbusHoldingRegisterCount;
  const std::string kind = input ? "input" : "holding";
  if (count == 0 || count > kModbusMaxReadRegisters) {
    return reject(ModbusExceptionCode::kIllegalDataValue,
                  "a read of " + std::to_string(count) + " registers (1 to " +
                      std::to_string(kModbusMaxReadRegisters) + ")");
  }
  if (std::uint32_t{address} + count > size) {
    const std::uint32_t first_bad = std::max<std::uint32_t>(address, size);
    return reject(ModbusExceptionCode::kIllegalDataAddress,
                  kind + " register " + std::to_string(first_bad) + " does not exist (" + kind +
                      " registers are 0 to " + std::to_string(size - 1) + ")");
  }
  return std::nullopt;
}

}  // namespace gyrogate::protocol
