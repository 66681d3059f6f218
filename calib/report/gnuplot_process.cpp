#include "calib/report/gnuplot_process.hpp"

#include <cctype>
#include <chrono>
#include <utility>

#include "base/number_text.hpp"
#include "posix/piped_run.hpp"

namespace gyrogate::calib {

Expected<std::string> run_gnuplot_svg(const std::string& command, std::string_view script,
                                      std::string_view figure, double timeout_s) {
  const std::string where = "figure '" + std::string(figure) + "'";
  const std::string who = "gnuplot command '" + command + "'";
  posix::PipedRunOptions options;
  options.search_path = true;
  options.timeout = std::chrono::duration<double>(timeout_s);
  auto run = posix::run_piped({command}, script, options);
  if (!run) {
    const Error& e = run.error();
    if (e.where == "start") {
      return Error{where, who + " could not be started: " + e.what +
                              " (is gnuplot installed? Debian: apt-get install gnuplot-nox)"};
    }
    if (e.where == "timeout") {
      return Error{where, who + " did not finish within " + format_number("%g", timeout_s) +
                              " s and was killed"};
    }
    if (e.where == "pipe") return Error{where, "cannot create the pipes of " + who + ": " + e.what};
    if (e.where == "nonblocking") {
      return Error{where, "cannot make the pipes of " + who + " non-blocking: " + e.what};
    }
    if (e.where == "poll")
      return Error{where, "poll on the pipes of " + who + " failed: " + e.what};
    return Error{where, "waiting for " + who + " failed: " + e.what};
  }
  const posix::PipedRunOutput& r = run.value();
  auto quoted_stderr = [&] {
    std::string text = r.err;
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
    const std::size_t start = text.find_first_not_of(" \t\r\n");
    text = start == std::string::npos ? std::string() : text.substr(start);
    if (text.size() > 2000) text = "..." + text.substr(text.size() - 2000);
    return text.empty() ? std::string(" (no error output)") : ":\n" + text;
  };
  if (const auto signal_number = r.killed_by()) {
    return Error{where,
                 who + " was killed by signal " + std::to_string(*signal_number) + quoted_stderr()};
  }
  if (r.exit_code() != 0) {
    return Error{where, who + " exited with status " + std::to_string(r.exit_code().value_or(0)) +
                            quoted_stderr()};
  }
  if (r.input_written != script.size()) {
    return Error{where, who + " stopped reading its script after " +
                            std::to_string(r.input_written) + " of " +
                            std::to_string(script.size()) + " bytes" + quoted_stderr()};
  }
  if (r.out.find("<svg") == std::string::npos) {
    return Error{where, who + " wrote no SVG (" + std::to_string(r.out.size()) +
                            " bytes on its standard output)" + quoted_stderr()};
  }
  return std::move(run).value().out;
}

}  // namespace gyrogate::calib
