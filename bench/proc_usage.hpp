// What one process costs, read from /proc: CPU time of all its threads (/proc/<pid>/stat utime
// + stime, in clock ticks of sysconf(_SC_CLK_TCK), usually 10 ms; and the scheduler's own
// nanosecond count, the first field of /proc/<pid>/task/*/schedstat summed over the threads
// alive at the time of reading) and resident memory (/proc/<pid>/status VmRSS).
//
// Pure reads, no state; callable from any thread. Errors: a process that is gone or a file that
// does not parse, naming the file.
#pragma once

#include <sys/types.h>

#include <cstdint>

#include "base/expected.hpp"

namespace gyrogate::bench {

struct ProcUsage {
  double cpu_s = 0.0;            // user + system time since the process started, all threads
  double schedstat_cpu_s = 0.0;  // time on a CPU, live threads (0 without CONFIG_SCHEDSTATS)
  std::uint64_t rss_kb = 0;      // resident set size
};

[[nodiscard]] Expected<ProcUsage> read_proc_usage(pid_t pid);

}  // namespace gyrogate::bench
