#include "calib/io/text_file.hpp"

#include <fstream>
#include <sstream>
#include <system_error>

namespace gyrogate::calib {

Status write_file_atomically(const std::filesystem::path& path,
                             const std::function<Status(std::ostream&)>& write) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return Error{tmp.string(), "cannot be opened for writing"};
    if (auto s = write(out); !s) return s;
    out.flush();
    if (!out) return Error{tmp.string(), "write failed"};
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return Error{path.string(), "cannot replace it: " + ec.message()};
  return Done{};
}

Status save_text(const std::filesystem::path& path, const std::string& text) {
  return write_file_atomically(path, [&](std::ostream& out) -> Status {
    out << text;
    return Done{};
  });
}

Expected<std::string> load_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string(), "cannot be opened for reading"};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace gyrogate::calib
