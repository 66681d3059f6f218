// Whole files of text, read and written by gyrocal: a file is written through a temporary beside
// it and a rename, so a reader never sees half a file. Blocking file I/O; any thread (two writers
// of the same path race on its temporary).
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

#include "base/expected.hpp"

namespace gyrogate::calib {

// Writes PATH.tmp through `write` and renames it to PATH. Errors name the temporary (cannot be
// opened, write failed) or the path (cannot replace it), or are `write`'s own.
[[nodiscard]] Status write_file_atomically(const std::filesystem::path& path,
                                           const std::function<Status(std::ostream&)>& write);

// Writes text the same way (model files, reports).
[[nodiscard]] Status save_text(const std::filesystem::path& path, const std::string& text);
// The whole file; fails (naming the path) when it cannot be opened.
[[nodiscard]] Expected<std::string> load_text(const std::filesystem::path& path);

}  // namespace gyrogate::calib
