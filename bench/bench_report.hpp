// What gateway_bench makes of its result JSON: the goals checked against the figures, a
// human summary (Markdown tables), and the comparison of two result files.
//
// Result layout (format 1; every key optional, a scenario that did not run is absent, one that
// failed holds {"error": message}):
//   latency                       run_latency (User-Mode Linux or a host with vcan)
//   throughput.host, .uml         run_throughput
//   cpu.host                      run_steady, 2 kHz, no Modbus client
//   modbus.host                   run_steady, 2 kHz, one Modbus client
//   processing                    the gateway's own processing time, gathered from the above
//   goals                         evaluate_goals()
// Pure functions of JSON values; any thread.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace gyrogate::bench {

// One entry per goal of the issue: {id, what, value, unit, limit, comparison ("<=" | ">=" |
// "<"), met, complete (false when the run was shorter than the issue asks), where}; goals whose
// figure is missing (scenario not run or failed) are listed with "value": null and "met": null.
[[nodiscard]] nlohmann::json evaluate_goals(const nlohmann::json& result);

// The goals table and the latency table, as Markdown.
[[nodiscard]] std::string summary_text(const nlohmann::json& result);

// Every numeric figure of both files side by side (a, b, b / a), the per-second samples left
// out, then the goals met in each.
[[nodiscard]] std::string compare_text(const nlohmann::json& a, const nlohmann::json& b);

}  // namespace gyrogate::bench
