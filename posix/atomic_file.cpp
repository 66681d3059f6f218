#include "posix/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <string>
#include <system_error>

#include "posix/errno_text.hpp"

namespace gyrogate::posix {
namespace {

constexpr mode_t kNewFileMode = 0644;
constexpr int kMaxSymlinkDepth = 8;

std::string quoted(const std::filesystem::path& path) { return "'" + path.string() + "'"; }

// `call` is the call as written in a message, arguments included: "fsync('/etc')".
Error failed(const std::filesystem::path& where, const std::string& call, int error_number) {
  return Error{where.string(), call + " failed: " + describe_errno(error_number)};
}

// The file a write of `path` should replace: `path`, or the end of its chain of symlinks.
Expected<std::filesystem::path> write_target(const std::filesystem::path& path) {
  std::filesystem::path target = path;
  for (int depth = 0; depth <= kMaxSymlinkDepth; ++depth) {
    struct stat st {};
    if (::lstat(target.c_str(), &st) != 0) {
      const int e = errno;
      if (e == ENOENT) return target;
      return failed(path, "lstat(" + quoted(target) + ")", e);
    }
    if (!S_ISLNK(st.st_mode)) return target;
    std::error_code ec;
    std::filesystem::path next = std::filesystem::read_symlink(target, ec);
    if (ec) return failed(path, "readlink(" + quoted(target) + ")", ec.value());
    target = next.is_absolute() ? next : target.parent_path() / next;
  }
  return failed(path, "lstat(" + quoted(target) + ")", ELOOP);
}

// Writes all of `text` to `fd`, retrying short writes and EINTR; 0 or the errno.
int write_all(int fd, std::string_view text) {
  while (!text.empty()) {
    const ssize_t n = ::write(fd, text.data(), text.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    text.remove_prefix(static_cast<std::size_t>(n));
  }
  return 0;
}

std::atomic<unsigned> temporary_counter{0};

// "<pid>-<n>" with both decimal: the pid, else 0.
pid_t temporary_owner(std::string_view suffix) {
  const auto dash = suffix.find('-');
  if (dash == 0 || dash == std::string_view::npos || dash + 1 == suffix.size()) return 0;
  const auto digits = [](std::string_view t) {
    return std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!digits(suffix.substr(0, dash)) || !digits(suffix.substr(dash + 1)) || dash > 9) return 0;
  return static_cast<pid_t>(std::stol(std::string(suffix.substr(0, dash))));
}

// Removes the temporaries of `target` that savers which no longer run left behind (killed
// between creating and renaming theirs): ".<name>.tmp-<pid>-<n>" regular files whose pid is not
// a process (kill(pid, 0) gives ESRCH). Best effort: a failure here never fails the save. The
// temporaries of running processes, this one's included, are left alone.
void remove_stale_temporaries(const std::filesystem::path& directory,
                              const std::filesystem::path& target) {
  const std::string prefix = "." + target.filename().string() + ".tmp-";
  std::error_code ec;
  std::filesystem::directory_iterator it(directory, ec);
  for (; !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!name.starts_with(prefix)) continue;
    const pid_t owner = temporary_owner(std::string_view(name).substr(prefix.size()));
    if (owner <= 0 || owner == ::getpid()) continue;
    if (::kill(owner, 0) == 0 || errno != ESRCH) continue;
    struct stat st {};
    if (::lstat(it->path().c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    ::unlink(it->path().c_str());
  }
}

}  // namespace

Status write_file_atomically(const std::filesystem::path& path, std::string_view text) {
  if (path.empty()) return Error{"file", "the path is empty"};
  Expected<std::filesystem::path> resolved = write_target(path);
  if (!resolved) return resolved.error();
  const std::filesystem::path& target = resolved.value();

  mode_t mode = kNewFileMode;
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode)) {
      return Error{path.string(), "'" + target.string() + "' is not a regular file"};
    }
    mode = st.st_mode & 07777;
  } else if (const int e = errno; e != ENOENT) {
    return failed(path, "stat(" + quoted(target) + ")", e);
  }

  std::filesystem::path directory = target.parent_path();
  if (directory.empty()) directory = ".";
  const std::filesystem::path temporary =
      directory / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                   std::to_string(temporary_counter.fetch_add(1) + 1));

  remove_stale_temporaries(directory, target);

  int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) {
    const int e = errno;
    return failed(path, "open(" + quoted(temporary) + ", O_CREAT|O_EXCL)", e);
  }
  // From here on, a failure closes and removes the temporary.
  const auto abandon = [&](const std::string& call, int error_number) {
    if (fd >= 0) ::close(fd);
    ::unlink(temporary.c_str());
    return failed(path, call, error_number);
  };
  if (::fchmod(fd, mode) != 0) {
    const int e = errno;
    return abandon("fchmod(" + quoted(temporary) + ")", e);
  }
  if (const int e = write_all(fd, text); e != 0) {
    return abandon("write(" + quoted(temporary) + ")", e);
  }
  if (::fsync(fd) != 0) {
    const int e = errno;
    return abandon("fsync(" + quoted(temporary) + ")", e);
  }
  const int closed = ::close(fd);
  fd = -1;
  if (closed != 0) {
    const int e = errno;
    return abandon("close(" + quoted(temporary) + ")", e);
  }
  if (::rename(temporary.c_str(), target.c_str()) != 0) {
    const int e = errno;
    return abandon("rename(" + quoted(temporary) + ", " + quoted(target) + ")", e);
  }

  // The new file is in place; make the rename durable.
  const int dir_fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd < 0) {
    const int e = errno;
    return failed(path, "open(" + quoted(directory) + ", O_DIRECTORY)", e);
  }
  const int synced = ::fsync(dir_fd);
  const int sync_errno = errno;
  ::close(dir_fd);
  if (synced != 0) return failed(path, "fsync(" + quoted(directory) + ")", sync_errno);
  return Done{};
}

Expected<std::string> read_whole_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    return failed(path, "open(" + quoted(path) + ")", e);
  }
  std::string text;
  std::array<char, 8192> buffer{};
  for (;;) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(fd);
      return failed(path, "read(" + quoted(path) + ")", e);
    }
    if (n == 0) break;
    text.append(buffer.data(), static_cast<std::size_t>(n));
  }
  ::close(fd);
  return text;
}

}  // namespace gyrogate::posix
