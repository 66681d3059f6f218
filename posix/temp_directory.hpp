// A directory of our own under the system's temporary directory (TMPDIR, else /tmp), made by
// mkdtemp (mode 0700, a name no other process has), removed with everything in it when the
// object that owns it last is destroyed.
//
// Ownership: move-only; the directory is removed exactly once. A moved-from object holds no path.
// Thread-safety: none; one thread uses an object. Objects share no state.
#pragma once

#include <filesystem>
#include <string_view>

#include "base/expected.hpp"

namespace gyrogate::posix {

class TempDirectory {
 public:
  // "<tmp>/<stem>-XXXXXX". The Error names the path tried (the X's as mkdtemp left them) and
  // the errno text.
  [[nodiscard]] static Expected<TempDirectory> create(std::string_view stem);

  TempDirectory(TempDirectory&& other) noexcept;
  TempDirectory& operator=(TempDirectory&&) = delete;
  TempDirectory(const TempDirectory&) = delete;
  TempDirectory& operator=(const TempDirectory&) = delete;
  ~TempDirectory();

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  explicit TempDirectory(std::filesystem::path path) noexcept : path_(std::move(path)) {}
  std::filesystem::path path_;
};

}  // namespace gyrogate::posix
