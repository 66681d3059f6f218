#include "calib/report/gnuplot_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <tuple>
#include <utility>

#include "base/number_text.hpp"
#include "posix/child_process.hpp"
#include "posix/errno_text.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::calib {

namespace {

bool set_nonblocking(int fd) {
  const int flags = ::fcntl(fd, F_GETFL);
  return flags >= 0 && ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0;
}

std::string errno_text(int e) { return posix::describe_errno(e); }

}  // namespace

Expected<std::string> run_gnuplot_svg(const std::string& command, std::string_view script,
                                      std::string_view figure, double timeout_s) {
  const std::string where = "figure '" + std::string(figure) + "'";
  const std::string who = "gnuplot command '" + command + "'";
  int in_pair[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, in_pair) != 0) {
    return Error{where, "cannot create the pipe to " + who + ": " + errno_text(errno)};
  }
  posix::UniqueFd to_child(in_pair[0]), child_in(in_pair[1]);
  int out_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) {
    return Error{where, "cannot create the pipe from " + who + ": " + errno_text(errno)};
  }
  posix::UniqueFd from_child(out_pipe[0]), child_out(out_pipe[1]);
  int err_pipe[2];
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    return Error{where, "cannot create the pipe from " + who + ": " + errno_text(errno)};
  }
  posix::UniqueFd errors_from_child(err_pipe[0]), child_err(err_pipe[1]);

  posix::ChildOptions options;
  options.stdin_fd = child_in.get();
  options.stdout_fd = child_out.get();
  options.stderr_fd = child_err.get();
  options.search_path = true;
  auto spawned = posix::ChildProcess::spawn({command}, options);
  if (!spawned) {
    return Error{where, who + " could not be started: " + spawned.error().what +
                            " (is gnuplot installed? Debian: apt-get install gnuplot-nox)"};
  }
  posix::ChildProcess child = std::move(spawned).value();
  child_in.reset();
  child_out.reset();
  child_err.reset();
  if (!set_nonblocking(to_child.get()) || !set_nonblocking(from_child.get()) ||
      !set_nonblocking(errors_from_child.get())) {
    return Error{where, "cannot make the pipes of " + who + " non-blocking: " + errno_text(errno)};
  }

  std::string out, err;
  constexpr std::size_t kMaxStderr = 1 << 16;
  std::size_t written = 0;
  if (script.empty()) to_child.reset();
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(timeout_s));
  char buffer[1 << 16];
  while (from_child.valid() || errors_from_child.valid()) {
    pollfd fds[3];
    nfds_t count = 0;
    int w = -1, o = -1, e = -1;
    if (to_child.valid()) {
      w = static_cast<int>(count);
      fds[count++] = {to_child.get(), POLLOUT, 0};
    }
    if (from_child.valid()) {
      o = static_cast<int>(count);
      fds[count++] = {from_child.get(), POLLIN, 0};
    }
    if (errors_from_child.valid()) {
      e = static_cast<int>(count);
      fds[count++] = {errors_from_child.get(), POLLIN, 0};
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      child.signal(SIGKILL);
      return Error{where, who + " did not finish within " + format_number("%g", timeout_s) +
                              " s and was killed"};
    }
    const int ready = ::poll(fds, count, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready < 0) {
      if (errno == EINTR) continue;
      return Error{where, "poll on the pipes of " + who + " failed: " + errno_text(errno)};
    }
    if (w >= 0 && (fds[w].revents & (POLLOUT | POLLERR | POLLHUP)) != 0) {
      const std::size_t chunk = std::min<std::size_t>(script.size() - written, 1 << 16);
      const ssize_t n = ::send(to_child.get(), script.data() + written, chunk, MSG_NOSIGNAL);
      if (n > 0) {
        written += static_cast<std::size_t>(n);
        if (written == script.size()) to_child.reset();  // end of file for gnuplot
      } else if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        to_child.reset();  // gnuplot stopped reading (it failed or quit): read what it said
      }
    }
    for (auto [index, fd, text] :
         {std::tuple{o, &from_child, &out}, std::tuple{e, &errors_from_child, &err}}) {
      if (index < 0 || (fds[index].revents & (POLLIN | POLLERR | POLLHUP)) == 0) continue;
      const ssize_t n = ::read(fd->get(), buffer, sizeof buffer);
      if (n > 0) {
        if (text != &err || err.size() < kMaxStderr)
          text->append(buffer, static_cast<std::size_t>(n));
      } else if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
        fd->reset();
      }
    }
  }
  to_child.reset();
  const int status = child.wait();
  auto quoted_stderr = [&] {
    std::string text = err;
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
    const std::size_t start = text.find_first_not_of(" \t\r\n");
    text = start == std::string::npos ? std::string() : text.substr(start);
    if (text.size() > 2000) text = "..." + text.substr(text.size() - 2000);
    return text.empty() ? std::string(" (no error output)") : ":\n" + text;
  };
  if (status < 0) return Error{where, "waiting for " + who + " failed: " + errno_text(errno)};
  if (WIFSIGNALED(status)) {
    return Error{
        where, who + " was killed by signal " + std::to_string(WTERMSIG(status)) + quoted_stderr()};
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return Error{where, who + " exited with status " + std::to_string(WEXITSTATUS(status)) +
                            quoted_stderr()};
  }
  if (written != script.size()) {
    return Error{where, who + " stopped reading its script after " + std::to_string(written) +
                            " of " + std::to_string(script.size()) + " bytes" + quoted_stderr()};
  }
  if (out.find("<svg") == std::string::npos) {
    return Error{where, who + " wrote no SVG (" + std::to_string(out.size()) +
                            " bytes on its standard output)" + quoted_stderr()};
  }
  return out;
}

}  // namespace gyrogate::calib
