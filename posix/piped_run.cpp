#include "posix/piped_run.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <tuple>
#include <utility>

#include "posix/child_process.hpp"
#include "posix/errno_text.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::posix {
namespace {

bool set_nonblocking(int fd) {
  const int flags = ::fcntl(fd, F_GETFL);
  return flags >= 0 && ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0;
}

Error failed(const char* step) { return Error{step, describe_errno(errno)}; }

}  // namespace

Expected<PipedRunOutput> run_piped(const std::vector<std::string>& argv, std::string_view input,
                                   const PipedRunOptions& options) {
  // The input goes through a socket (send with MSG_NOSIGNAL: no SIGPIPE when the child quits).
  int in_pair[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, in_pair) != 0) return failed("pipe");
  UniqueFd to_child(in_pair[0]), child_in(in_pair[1]);
  int out_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) return failed("pipe");
  UniqueFd from_child(out_pipe[0]), child_out(out_pipe[1]);
  int err_pipe[2];
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) return failed("pipe");
  UniqueFd errors_from_child(err_pipe[0]), child_err(err_pipe[1]);

  ChildOptions child_options;
  child_options.stdin_fd = child_in.get();
  child_options.stdout_fd = child_out.get();
  child_options.stderr_fd = child_err.get();
  child_options.search_path = options.search_path;
  auto spawned = ChildProcess::spawn(argv, child_options);
  if (!spawned) return Error{"start", spawned.error().what};
  ChildProcess child = std::move(spawned).value();
  child_in.reset();
  child_out.reset();
  child_err.reset();
  if (!set_nonblocking(to_child.get()) || !set_nonblocking(from_child.get()) ||
      !set_nonblocking(errors_from_child.get())) {
    return failed("nonblocking");
  }

  PipedRunOutput result;
  if (input.empty()) to_child.reset();
  const auto deadline =
      std::chrono::steady_clock::now() +
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(options.timeout);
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
      return Error{"timeout", ""};
    }
    const int ready = ::poll(fds, count, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready < 0) {
      if (errno == EINTR) continue;
      return failed("poll");
    }
    if (w >= 0 && (fds[w].revents & (POLLOUT | POLLERR | POLLHUP)) != 0) {
      const std::size_t chunk = std::min<std::size_t>(input.size() - result.input_written, 1 << 16);
      const ssize_t n =
          ::send(to_child.get(), input.data() + result.input_written, chunk, MSG_NOSIGNAL);
      if (n > 0) {
        result.input_written += static_cast<std::size_t>(n);
        if (result.input_written == input.size()) to_child.reset();  // end of file for the child
      } else if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        to_child.reset();  // the child stopped reading (it failed or quit): read what it said
      }
    }
    for (auto [index, fd, text] : {std::tuple{o, &from_child, &result.out},
                                   std::tuple{e, &errors_from_child, &result.err}}) {
      if (index < 0 || (fds[index].revents & (POLLIN | POLLERR | POLLHUP)) == 0) continue;
      const ssize_t n = ::read(fd->get(), buffer, sizeof buffer);
      if (n > 0) {
        if (text != &result.err || result.err.size() < options.max_stderr_bytes) {
          text->append(buffer, static_cast<std::size_t>(n));
        }
      } else if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
        fd->reset();
      }
    }
  }
  to_child.reset();
  result.wait_status = child.wait();
  if (result.wait_status < 0) return failed("wait");
  return result;
}

}  // namespace gyrogate::posix
