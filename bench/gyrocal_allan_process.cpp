// `gyrocal allan` of 10 M samples read from a CSV, end to end as a process (read, checks, curve,
// intervals, fit, output), against the CSV read alone (the same import, in this process): the
// ratio's goal is <= 3 (docs/performance.md). Not a Google Benchmark program: it runs a child
// process and compares two figures.
//   build/release/bench/gyrocal_allan_process [--samples N] [--repeat R]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "calib/io/text_file.hpp"
#include "calib/recording/gyro_csv_import.hpp"
#include "calib/sim/normal_source.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kColumns = "time=Time (s),x=Gyroscope X (deg/s)";

// A Fusion-layout CSV of white noise plus a bias at 2 kHz, written once.
void WriteCsv(const fs::path& path, std::size_t samples) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << "Time (s),Gyroscope X (deg/s)\n";
  gyrogate::calib::NormalSource normal(20261220);
  std::string buffer;
  char line[64];
  for (std::size_t i = 0; i < samples; ++i) {
    const int n = std::snprintf(line, sizeof line, "%.4f,%.6f\n", static_cast<double>(i) * 0.0005,
                                0.3 + 0.01 * normal.normal());
    buffer.append(line, static_cast<std::size_t>(n));
    if (buffer.size() > (1 << 20)) {
      out << buffer;
      buffer.clear();
    }
  }
  out << buffer;
}

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t samples = 10'000'000;
  int repeat = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--samples") samples = std::stoul(argv[i + 1]);
    if (a == "--repeat") repeat = std::stoi(argv[i + 1]);
  }
  const fs::path dir = fs::path(GYROGATE_BINARY_DIR) / "bench-data";
  fs::create_directories(dir);
  const fs::path csv = dir / ("gyro-" + std::to_string(samples) + ".csv");
  if (!fs::exists(csv)) {
    std::fprintf(stderr, "writing %s ...\n", csv.c_str());
    WriteCsv(csv, samples);
  }
  const double mb = static_cast<double>(fs::file_size(csv)) / 1e6;

  gyrogate::calib::ImportOptions options;
  options.columns = gyrogate::calib::parse_column_mapping(kColumns).value();
  double read_s = 1e300, process_s = 1e300;
  for (int r = 0; r < repeat; ++r) {
    const Clock::time_point t0 = Clock::now();
    auto text = gyrogate::calib::load_text(csv);
    auto imported = gyrogate::calib::import_gyro_csv(text.value(), csv.string(), options);
    if (!imported || imported.value().size() != samples) {
      std::fprintf(stderr, "import failed\n");
      return 1;
    }
    read_s = std::min(read_s, Seconds(t0));
  }
  const std::string command = std::string("'") + GYROCAL_PATH + "' allan -r '" + csv.string() +
                              "' --columns '" + kColumns + "' --format csv > /dev/null 2>&1";
  for (int r = 0; r < repeat; ++r) {
    const Clock::time_point t0 = Clock::now();
    if (std::system(command.c_str()) != 0) {
      std::fprintf(stderr, "gyrocal failed: %s\n", command.c_str());
      return 1;
    }
    process_s = std::min(process_s, Seconds(t0));
  }
  const double ratio = process_s / read_s;
  std::printf("samples %zu (%.0f MB CSV), fastest of %d\n", samples, mb, repeat);
  std::printf("csv read alone (load + import):      %.3f s\n", read_s);
  std::printf("gyrocal allan, process, end to end:  %.3f s\n", process_s);
  std::printf("ratio %.2f (goal <= 3): %s\n", ratio, ratio <= 3.0 ? "met" : "NOT met");
  return ratio <= 3.0 ? 0 : 2;
}
