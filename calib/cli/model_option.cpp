#include "calib/cli/model_option.hpp"

#include <utility>

#include "calib/io/text_file.hpp"

namespace gyrogate::calib {

Expected<model::AnyModelFile> load_model_file(const std::string& path) {
  auto text = load_text(path);
  if (!text) return text.error();
  auto parsed = model::parse_any_model_file(text.value());
  if (!parsed) return Error{path + ": " + parsed.error().where, parsed.error().what};
  return std::move(parsed).value();
}

Expected<std::optional<model::AnyModelFile>> load_model_option(const std::string& path) {
  if (path.empty()) return std::optional<model::AnyModelFile>{};
  auto file = load_model_file(path);
  if (!file) return file.error();
  return std::optional<model::AnyModelFile>{std::move(file).value()};
}

}  // namespace gyrogate::calib
