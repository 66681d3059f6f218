// gnuplot run as a child process (no shell) with a script on its standard input and the SVG read
// from its standard output. Thread-safety: shares no state; several may run at once (each child's
// pipes are close-on-exec, so no other child inherits them).
#pragma once

#include <string>
#include <string_view>

#include "base/expected.hpp"

namespace gyrogate::calib {

// Runs `command` with `script` on its standard input and returns its standard output (the SVG
// for the svg terminal). Errors, `where` = "figure '<figure>'": the command could not be started
// (the command and strerror are named), it exited with a non-zero status or was killed by a
// signal (gnuplot's standard error is quoted, up to 2000 characters), it ran longer than
// timeout_s (then it is killed), or its output holds no <svg element.
[[nodiscard]] Expected<std::string> run_gnuplot_svg(const std::string& command,
                                                    std::string_view script,
                                                    std::string_view figure,
                                                    double timeout_s = 60.0);

}  // namespace gyrogate::calib
