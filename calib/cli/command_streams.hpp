// Where a gyrocal command writes: its results (`out`, the program's standard output) and its
// notes, warnings and progress (`err`, standard error). A command's error is its return value,
// which gyrocal_main.cpp prints as "gyrocal: error: WHERE: WHAT" and turns into exit code 1.
// The streams are not owned; tests pass streams of their own (open_memstream).
#pragma once

#include <cstdio>

namespace gyrogate::calib {

struct CommandStreams {
  std::FILE* out = stdout;
  std::FILE* err = stderr;
};

}  // namespace gyrogate::calib
