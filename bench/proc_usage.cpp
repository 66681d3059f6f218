#include "bench/proc_usage.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace gyrogate::bench {

Expected<ProcUsage> read_proc_usage(pid_t pid) {
  const std::string base = "/proc/" + std::to_string(pid);
  ProcUsage u;
  {
    std::ifstream in(base + "/stat");
    std::string line;
    if (!std::getline(in, line)) return Error{base + "/stat", "cannot be read (process gone?)"};
    // The command name (field 2) is in parentheses and may hold spaces: parse after the last ')'.
    const auto close = line.rfind(')');
    if (close == std::string::npos) return Error{base + "/stat", "no ')' after the name"};
    std::istringstream fields(line.substr(close + 1));
    std::string f;
    unsigned long long utime = 0, stime = 0;
    // Fields 3 (state) to 13 come first; utime and stime are fields 14 and 15.
    for (int i = 3; i <= 13; ++i) fields >> f;
    fields >> utime >> stime;
    if (!fields) return Error{base + "/stat", "utime / stime fields missing"};
    const double tick_s = 1.0 / static_cast<double>(::sysconf(_SC_CLK_TCK));
    u.cpu_s = static_cast<double>(utime + stime) * tick_s;
  }
  {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(base + "/task", ec)) {
      std::ifstream in(e.path() / "schedstat");
      unsigned long long on_cpu_ns = 0;
      if (in >> on_cpu_ns) u.schedstat_cpu_s += static_cast<double>(on_cpu_ns) * 1e-9;
    }
  }
  {
    std::ifstream in(base + "/status");
    std::string line;
    bool found = false;
    while (std::getline(in, line)) {
      if (line.rfind("VmRSS:", 0) == 0) {
        u.rss_kb = std::stoull(line.substr(6));
        found = true;
        break;
      }
    }
    if (!found) return Error{base + "/status", "no VmRSS line"};
  }
  return u;
}

}  // namespace gyrogate::bench
