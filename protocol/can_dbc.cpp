// The DBC file of a CAN layout (generate_dbc(), protocol/can_layout.hpp; gyrogate --print-dbc,
// config/gyrogate.dbc).
#include <array>
#include <charconv>
#include <string>
#include <string_view>

#include "protocol/can_layout.hpp"

namespace gyrogate::protocol {
namespace {

// A number in plain decimal notation ("0.00006103515625"), for DBC numbers: some DBC parsers
// read no exponent.
std::string format_dbc_number(double v) {
  std::array<char, 400> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::fixed);
  return std::string(buf.data(), r.ptr);
}

std::uint32_t dbc_id(const CanFrameLayout& f) { return f.extended ? (f.id | 0x80000000U) : f.id; }

}  // namespace

std::string generate_dbc(const CanLayout& layout) {
  std::string out;
  out += "VERSION \"\"\n\n\n";
  out += "NS_ :\n";
  for (const std::string_view ns : {"NS_DESC_",     "CM_",
                                    "BA_DEF_",      "BA_",
                                    "VAL_",         "CAT_DEF_",
                                    "CAT_",         "FILTER",
                                    "BA_DEF_DEF_",  "EV_DATA_",
                                    "ENVVAR_DATA_", "SGTYPE_",
                                    "SGTYPE_VAL_",  "BA_DEF_SGTYPE_",
                                    "BA_SGTYPE_",   "SIG_TYPE_REF_",
                                    "VAL_TABLE_",   "SIG_GROUP_",
                                    "SIG_VALTYPE_", "SIGTYPE_VALTYPE_",
                                    "BO_TX_BU_",    "BA_DEF_REL_",
                                    "BA_REL_",      "BA_DEF_DEF_REL_",
                                    "BU_SG_REL_",   "BU_EV_REL_",
                                    "BU_BO_REL_",   "SG_MUL_VAL_"}) {
    out += "\t";
    out += ns;
    out += "\n";
  }
  out += "\nBS_:\n\nBU_: GYROGATE SERVO\n\n";

  for (const CanFrameLayout* f : layout.frames()) {
    out += "\nBO_ " + std::to_string(dbc_id(*f)) + " " + f->name + ": " + std::to_string(f->dlc) +
           " GYROGATE\n";
    for (const CanSignal& s : f->signals) {
      out += " SG_ " + s.name + " : " + std::to_string(s.start_bit) + "|" +
             std::to_string(s.length) + "@" + (s.little_endian ? "1" : "0") +
             (s.is_signed ? "-" : "+") + " (" + format_dbc_number(s.factor) + "," +
             format_dbc_number(s.offset) + ") [" + format_dbc_number(s.min) + "|" +
             format_dbc_number(s.max) + "] \"" + s.unit + "\" SERVO\n";
    }
  }
  out += "\n\n";

  out +=
      "CM_ \"gyrogate CAN output. Generated from protocol/can_layout.cpp "
      "(gyrogate --print-dbc); do not edit by hand.\";\n";
  out +=
      "CM_ BU_ GYROGATE \"The gyro gateway: gyro rates in on RS422, compensated rates out "
      "on CAN\";\n";
  out += "CM_ BU_ SERVO \"The servo controller that uses the rates as loop feedback\";\n";
  for (const CanFrameLayout* f : layout.frames()) {
    const std::string id = std::to_string(dbc_id(*f));
    if (!f->comment.empty()) out += "CM_ BO_ " + id + " \"" + f->comment + "\";\n";
    for (const CanSignal& s : f->signals) {
      if (!s.comment.empty()) out += "CM_ SG_ " + id + " " + s.name + " \"" + s.comment + "\";\n";
    }
  }

  out += "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 " + std::to_string(kCanMaxPeriodMs) + ";\n";
  out += "BA_DEF_DEF_ \"GenMsgCycleTime\" 0;\n";
  for (const CanFrameLayout* f : layout.frames()) {
    if (f->trigger == CanTrigger::kPeriodic && f->period_ms > 0) {
      out += "BA_ \"GenMsgCycleTime\" BO_ " + std::to_string(dbc_id(*f)) + " " +
             std::to_string(f->period_ms) + ";\n";
    }
  }

  for (const CanFrameLayout* f : layout.frames()) {
    for (const CanSignal& s : f->signals) {
      if (s.values.empty()) continue;
      out += "VAL_ " + std::to_string(dbc_id(*f)) + " " + s.name;
      for (const CanValueName& v : s.values) {
        out += " " + std::to_string(v.raw) + " \"" + v.name + "\"";
      }
      out += " ;\n";
    }
  }
  return out;
}

}  // namespace gyrogate::protocol
