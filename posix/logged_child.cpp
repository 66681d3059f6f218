#include "posix/logged_child.hpp"

#include <fcntl.h>

#include <cerrno>
#include <fstream>
#include <sstream>
#include <thread>
#include <utility>

#include "posix/errno_text.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::posix {

Expected<LoggedChild> LoggedChild::start(const std::vector<std::string>& argv,
                                         const std::filesystem::path& log, ChildOptions options,
                                         LogMode mode) {
  const int flags =
      O_WRONLY | O_CREAT | O_CLOEXEC | (mode == LogMode::kAppend ? O_APPEND : O_TRUNC);
  UniqueFd fd(::open(log.c_str(), flags, 0644));
  if (!fd.valid()) return Error{log.string(), "cannot open the log: " + describe_errno(errno)};
  options.stdin_fd = -1;
  options.stdout_fd = fd.get();
  options.stderr_fd = fd.get();
  auto child = ChildProcess::spawn(argv, options);
  if (!child) return child.error();
  return LoggedChild(std::move(child).value(), log);
}

std::string LoggedChild::log() const {
  std::ifstream in(log_, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t LoggedChild::count_in_log(const std::string& text) const {
  const std::string l = log();
  std::size_t n = 0;
  for (auto p = l.find(text); p != std::string::npos; p = l.find(text, p + 1)) ++n;
  return n;
}

bool LoggedChild::wait_for_log(const std::string& text, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  for (;;) {
    if (log().find(text) != std::string::npos) return true;
    if (!running() || std::chrono::steady_clock::now() > end) {
      return log().find(text) != std::string::npos;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace gyrogate::posix
