#include "posix/temp_directory.hpp"

#include <stdlib.h>  // NOLINT(modernize-deprecated-headers): mkdtemp

#include <cerrno>
#include <string>
#include <system_error>
#include <utility>

#include "posix/errno_text.hpp"

namespace gyrogate::posix {

Expected<TempDirectory> TempDirectory::create(std::string_view stem) {
  std::error_code ec;
  std::filesystem::path base = std::filesystem::temp_directory_path(ec);
  if (ec) base = "/tmp";
  std::string pattern = (base / (std::string(stem) + "-XXXXXX")).string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    return Error{pattern, "cannot create a temporary directory: " + describe_errno(errno)};
  }
  return TempDirectory(std::move(pattern));
}

TempDirectory::TempDirectory(TempDirectory&& other) noexcept
    : path_(std::exchange(other.path_, {})) {}

TempDirectory::~TempDirectory() {
  if (!path_.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
}

}  // namespace gyrogate::posix
