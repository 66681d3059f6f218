#include "calib/io/toml_document.hpp"

namespace gyrogate::calib {
namespace {

std::string place(std::string_view source, const toml::source_position& p) {
  std::string text(source);
  if (p.line == 0) return text;
  return text + ":" + std::to_string(p.line) + ":" + std::to_string(p.column);
}

}  // namespace

Expected<toml::table> parse_toml_document(std::string_view text, std::string_view source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    return Error{place(source, e.source().begin),
                 "TOML syntax error: " + std::string(e.description())};
  }
}

std::string toml_place(const toml::node& node, std::string_view source) {
  return place(source, node.source().begin);
}

}  // namespace gyrogate::calib
