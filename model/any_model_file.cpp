#include "model/any_model_file.hpp"

#include <string>

namespace gyrogate::model {

Expected<AnyModelFile> parse_any_model_file(std::string_view text) {
  AnyModelFile f;
  auto v2 = parse_gyro_model_file(text);
  if (v2) {
    f.gyro = std::move(v2).value();
    return f;
  }
  if (v2.error().where != "schema_version") return v2.error();
  auto v1 = parse_axis_model_file(text);
  if (v1) {
    f.per_axis = std::move(v1).value();
    return f;
  }
  if (v1.error().where != "schema_version") return v1.error();
  // Neither schema: v1's message names the version the document declares.
  std::string what = v1.error().what;
  const std::string reads = "(this build reads version 1)";
  if (const auto at = what.find(reads); at != std::string::npos) {
    what.replace(at, reads.size(), "(this build reads versions 1 and 2)");
  }
  return Error{"schema_version", what};
}

std::string to_json(const AnyModelFile& file) {
  return file.gyro ? to_json(*file.gyro) : to_json(*file.per_axis);
}

}  // namespace gyrogate::model
