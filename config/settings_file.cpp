#include "config/settings_file.hpp"

#include <string>

#include "posix/atomic_file.hpp"

namespace gyrogate::config {

Status save_settings_file(const std::filesystem::path& path, const Settings& settings) {
  if (path.empty()) return Error{"settings file", "the path is empty"};
  return posix::write_file_atomically(path, to_toml(settings, CanIdKeys::kNonDefault));
}

Expected<Settings> load_settings_file(const std::filesystem::path& path) {
  Expected<std::string> text = posix::read_whole_file(path);
  if (!text) return text.error();
  return load_settings(text.value(), path.string());
}

}  // namespace gyrogate::config
