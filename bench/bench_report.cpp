#include "bench/bench_report.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <sstream>

namespace gyrogate::bench {

namespace {

using json = nlohmann::json;

// The number at `pointer` ("/latency/ratios/..."), if there is one.
std::optional<double> number_at(const json& j, const std::string& pointer) {
  const json::json_pointer p(pointer);
  if (!j.contains(p)) return std::nullopt;
  const json& v = j.at(p);
  if (v.is_boolean()) return v.get<bool>() ? 1.0 : 0.0;
  if (!v.is_number()) return std::nullopt;
  return v.get<double>();
}

std::string format_number(double v) {
  char buffer[64];
  if (v != 0.0 && (std::fabs(v) >= 1e7 || std::fabs(v) < 1e-3)) {
    std::snprintf(buffer, sizeof buffer, "%.4g", v);
  } else if (std::fabs(v - std::round(v)) < 1e-9) {
    std::snprintf(buffer, sizeof buffer, "%.0f", v);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.3f", v);
    std::string s = buffer;
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
    return s;
  }
  return buffer;
}

struct GoalSpec {
  const char* id;
  const char* what;
  const char* pointer;
  const char* unit;
  const char* comparison;
  double limit;
  const char* where;
  const char* complete_pointer;  // a figure that says how long the run was
  double complete_at;            // ... and how long the issue asks for
};

constexpr GoalSpec kGoals[] = {
    {"latency_p99_vs_relay",
     "gateway p99 / relay p99, Modbus server under load (median of the rounds' p99)",
     "/latency/rates/2000_hz/ratios/gateway_modbus_load_p99_over_relay_p99_median_of_rounds", "x",
     "<=", 1.5, "UML, vcan0, 2 kHz", "/latency/rates/2000_hz/frames", 100000},
    {"latency_p99_modbus_impact",
     "CAN latency p99 with Modbus load / without (median of the rounds' p99)",
     "/latency/rates/2000_hz/ratios/gateway_modbus_load_p99_over_gateway_p99_median_of_rounds", "x",
     "<=", 1.2, "UML, vcan0, 2 kHz", "/latency/rates/2000_hz/frames", 100000},
    {"latency_p99_vs_relay_idle_modbus",
     "gateway p99 / relay p99, Modbus server idle (median of the rounds' p99)",
     "/latency/rates/2000_hz/ratios/gateway_p99_over_relay_p99_median_of_rounds", "x", "<=", 1.5,
     "UML, vcan0, 2 kHz", "/latency/rates/2000_hz/frames", 100000},
    {"latency_p99_vs_relay_500hz",
     "gateway p99 / relay p99, Modbus server under load (median of the rounds' p99)",
     "/latency/rates/500_hz/ratios/gateway_modbus_load_p99_over_relay_p99_median_of_rounds", "x",
     "<=", 1.5, "UML, vcan0, 500 Hz", "/latency/rates/500_hz/frames", 25000},
    {"latency_p99_modbus_impact_500hz",
     "CAN latency p99 with Modbus load / without (median of the rounds' p99)",
     "/latency/rates/500_hz/ratios/gateway_modbus_load_p99_over_gateway_p99_median_of_rounds", "x",
     "<=", 1.2, "UML, vcan0, 500 Hz", "/latency/rates/500_hz/frames", 25000},
    {"latency_p99_vs_relay_idle_modbus_500hz",
     "gateway p99 / relay p99, Modbus server idle (median of the rounds' p99)",
     "/latency/rates/500_hz/ratios/gateway_p99_over_relay_p99_median_of_rounds", "x", "<=", 1.5,
     "UML, vcan0, 500 Hz", "/latency/rates/500_hz/frames", 25000},
    {"processing_p99_host",
     "gateway's own processing time p99 (read returned -> last send returned)",
     "/processing/host_2khz/p99_us", "us", "<", 20.0, "host, no CAN (sends skipped), 2 kHz",
     "/cpu/host/seconds", 60},
    {"throughput_host", "highest rate, fed flat out through a pty, zero lost",
     "/throughput/host/frames_per_s", "frames/s", ">=", 50000.0, "host, no CAN (sends skipped)",
     "/throughput/host/seconds", 59.9},
    {"throughput_host_lossless", "every frame of the throughput run decoded, none lost (1 = yes)",
     "/throughput/host/all_decoded_none_lost", "", ">=", 1.0, "host", "/throughput/host/seconds",
     59.9},
    {"cpu_2khz_host", "CPU at 2 kHz, all threads, % of one core", "/cpu/host/cpu_percent", "%", "<",
     2.0, "host, no CAN (sends skipped)", "/cpu/host/seconds", 599},
    {"rss_max_host", "resident memory, highest sample", "/cpu/host/rss_kb/max", "kB", "<", 20480.0,
     "host", "/cpu/host/seconds", 599},
    {"rss_flat_host", "resident memory growth, end - after 10 s",
     "/cpu/host/rss_kb/growth_after_10s", "kB", "<=", 256.0, "host", "/cpu/host/seconds", 599},
    {"modbus_reads_per_s", "Modbus reads/s, one client, 2 input registers, 2 kHz stream running",
     "/modbus/host/modbus/reads_per_s", "reads/s", ">=", 10000.0, "host, loopback",
     "/modbus/host/seconds", 59.9},
    {"modbus_p99", "Modbus response time p99", "/modbus/host/modbus/response/p99_us", "us", "<",
     1000.0, "host, loopback", "/modbus/host/seconds", 59.9},
};

bool compare(double value, const char* comparison, double limit) {
  const std::string c = comparison;
  if (c == "<") return value < limit;
  if (c == "<=") return value <= limit;
  return value >= limit;
}

void flatten(const json& j, const std::string& prefix, std::map<std::string, double>& out) {
  if (j.is_number()) {
    out[prefix] = j.get<double>();
  } else if (j.is_boolean()) {
    out[prefix] = j.get<bool>() ? 1.0 : 0.0;
  } else if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      if (k.rfind("samples", 0) == 0 || k == "goals") continue;
      flatten(v, prefix + "/" + k, out);
    }
  }
}

// A latency ratio measures nothing when the reference relay itself fell behind the feed: its
// rounds' median p99 above 2 frame periods means that frames queued behind each other, because
// the guest was saturated or descheduled by its host, and the figures are queueing. The reason,
// or nullopt.
std::optional<std::string> invalid_because(const json& result, const std::string& pointer) {
  const std::string prefix = "/latency/rates/";
  if (pointer.rfind(prefix, 0) != 0) return std::nullopt;
  const std::string rate =
      pointer.substr(prefix.size(), pointer.find('/', prefix.size()) - prefix.size());
  const auto hz = number_at(result, prefix + rate + "/rate_hz");
  const auto relay_p99 =
      number_at(result, prefix + rate + "/runs/relay/latency/p99_us_median_of_rounds");
  if (!hz || !relay_p99) return std::nullopt;
  const double limit_us = 2.0 * 1e6 / *hz;
  if (*relay_p99 <= limit_us) return std::nullopt;
  return "the reference relay fell behind (p99 " + format_number(*relay_p99) + " us > 2 frame " +
         "periods): the guest was saturated, the figures are queueing";
}

}  // namespace

json evaluate_goals(const json& result) {
  json goals = json::array();
  for (const GoalSpec& g : kGoals) {
    json e = {{"id", g.id},
              {"what", g.what},
              {"unit", g.unit},
              {"limit", g.limit},
              {"comparison", g.comparison},
              {"where", g.where}};
    const auto v = number_at(result, g.pointer);
    const std::optional<std::string> invalid = invalid_because(result, g.pointer);
    if (v && invalid) {
      e["value"] = *v;
      e["met"] = nullptr;
      e["complete"] = false;
      e["invalid"] = *invalid;
    } else if (v) {
      e["value"] = *v;
      e["met"] = compare(*v, g.comparison, g.limit);
      const auto length = number_at(result, g.complete_pointer);
      e["complete"] = length && *length >= g.complete_at;
    } else {
      e["value"] = nullptr;
      e["met"] = nullptr;
      e["complete"] = false;
    }
    goals.push_back(std::move(e));
  }
  return goals;
}

std::string summary_text(const json& result) {
  std::ostringstream s;
  s << "## gateway_bench" << (result.value("quick", false) ? " (quick run)" : "") << "\n\n";
  s << "| goal | figure | limit | met | where |\n|---|---:|---|---|---|\n";
  const json goals = result.contains("goals") ? result["goals"] : evaluate_goals(result);
  for (const json& g : goals) {
    const std::string unit = g["unit"].get<std::string>();
    s << "| " << g["what"].get<std::string>() << " | "
      << (g["value"].is_null() ? std::string("-")
                               : format_number(g["value"].get<double>()) + " " + unit)
      << " | " << g["comparison"].get<std::string>() << " "
      << format_number(g["limit"].get<double>()) << " " << unit << " | "
      << (g.contains("invalid")  ? "void: the relay fell behind"
          : g["met"].is_null()   ? "not run"
          : g["met"].get<bool>() ? "yes"
                                 : "**no**")
      << (g["complete"].get<bool>() || g["met"].is_null() ? "" : " (short run)") << " | "
      << g["where"].get<std::string>() << " |\n";
  }
  const auto per_round = [](const json& l) {
    std::string out;
    if (!l.contains("p99_us_per_round")) return out;
    for (const json& v : l["p99_us_per_round"]) {
      out += (out.empty() ? "" : ", ") + format_number(v.get<double>());
    }
    return out;
  };
  if (result.contains("/latency/rates"_json_pointer)) {
    for (const auto& [key, at] : result["latency"]["rates"].items()) {
      if (!at.contains("runs")) continue;
      const json& runs = at["runs"];
      s << "\nAdded latency, pty write returned -> CAN frame received ("
        << result["latency"].value("environment", std::string()) << ", "
        << format_number(at["frames"].get<double>()) << " frames per program at "
        << format_number(at["rate_hz"].get<double>()) << " Hz in " << at["rounds"]
        << " rounds), microseconds:\n\n";
      s << "| run | p50 | p99 | p99.9 | max | p99 per round | missing | feeder late p99 | own "
           "processing p99 |\n|---|---:|---:|---:|---:|---|---:|---:|---:|\n";
      for (const char* name : {"relay", "relay_gateway_calls", "gateway", "gateway_modbus_load",
                               "gateway_modbus_load_fifo"}) {
        if (!runs.contains(name)) continue;
        const json& r = runs[name];
        const json& l = r["latency"];
        s << "| " << name << " | " << format_number(l["p50_us"].get<double>()) << " | "
          << format_number(l["p99_us"].get<double>()) << " | "
          << format_number(l["p999_us"].get<double>()) << " | "
          << format_number(l["max_us"].get<double>()) << " | " << per_round(l) << " | "
          << r["frames_missing"] << " | " << format_number(r["feeder_late"]["p99_us"].get<double>())
          << " | "
          << (r.contains("processing") ? format_number(r["processing"]["p99_us"].get<double>())
                                       : std::string("-"))
          << " |\n";
      }
      if (runs.contains("gateway_modbus_load") && runs["gateway_modbus_load"].contains("modbus")) {
        const json& m = runs["gateway_modbus_load"]["modbus"];
        s << "\nModbus load during the loaded run (" << key
          << "): " << format_number(m["reads_per_s"].get<double>()) << " reads/s, p99 "
          << format_number(m["response"]["p99_us"].get<double>()) << " us.\n";
      }
    }
  }
  if (result.contains("processing")) {
    s << "\nThe gateway's own processing time (--stats-json), microseconds:\n\n"
         "| where | reads | p50 | p99 | p99.9 | max |\n|---|---:|---:|---:|---:|---:|\n";
    const auto cell = [](const json& p, const char* key) {
      return p.contains(key) && p[key].is_number() ? format_number(p[key].get<double>())
                                                   : std::string("-");
    };
    for (const auto& [where, p] : result["processing"].items()) {
      if (!p.is_object() || !p.contains("p99_us")) continue;
      s << "| " << where << " | " << cell(p, "reads") << " | " << cell(p, "p50_us") << " | "
        << cell(p, "p99_us") << " | " << cell(p, "p999_us") << " | " << cell(p, "max_us") << " |\n";
    }
  }
  if (result.contains("/cpu/host/cpu_percent"_json_pointer)) {
    const json& c = result["cpu"]["host"];
    s << "\nCPU at " << format_number(c["rate_hz"].get<double>()) << " Hz on the host over "
      << format_number(c["seconds"].get<double>()) << " s, % of one core (utime + stime; "
      << "scheduler ns count): gateway " << format_number(c["cpu_percent"].get<double>()) << " ("
      << format_number(c.value("schedstat_cpu_percent", 0.0)) << ")";
    if (c.contains("read_only_baseline")) {
      const json& b = c["read_only_baseline"];
      s << "; read-only baseline at the same time " << format_number(b["cpu_percent"].get<double>())
        << " (" << format_number(b.value("schedstat_cpu_percent", 0.0)) << ")";
    }
    s << "; VmRSS " << c["rss_kb"]["start"] << " -> " << c["rss_kb"]["end"] << " kB.\n";
  }
  if (result.contains("throughput")) {
    for (const auto& [where, t] : result["throughput"].items()) {
      if (!t.contains("frames_per_s")) continue;
      s << "\nThroughput (" << where << ", " << t["environment"].get<std::string>()
        << "): " << format_number(t["frames_per_s"].get<double>()) << " frames/s over "
        << format_number(t["seconds"].get<double>()) << " s, lost " << t["frames_lost"]
        << ", gateway CPU " << format_number(t.value("gateway_cpu_percent", 0.0))
        << " %, feeder CPU " << format_number(t.value("feeder_cpu_percent", 0.0)) << " %.\n";
    }
  }
  for (const auto& [key, part] : result.items()) {
    if (!part.is_object()) continue;
    if (part.contains("error"))
      s << "\n**" << key << " failed**: " << part["error"].get<std::string>() << "\n";
    for (const auto& [sub, v] : part.items()) {
      if (v.is_object() && v.contains("error")) {
        s << "\n**" << key << "." << sub << " failed**: " << v["error"].get<std::string>() << "\n";
      }
    }
  }
  return s.str();
}

std::string compare_text(const json& a, const json& b) {
  std::map<std::string, double> fa, fb;
  flatten(a, "", fa);
  flatten(b, "", fb);
  std::ostringstream s;
  s << "| figure | a | b | b / a |\n|---|---:|---:|---:|\n";
  std::map<std::string, bool> keys;
  for (const auto& [k, v] : fa) keys[k] = true;
  for (const auto& [k, v] : fb) keys[k] = true;
  for (const auto& [k, unused] : keys) {
    const auto ia = fa.find(k), ib = fb.find(k);
    s << "| " << k.substr(1) << " | " << (ia != fa.end() ? format_number(ia->second) : "-") << " | "
      << (ib != fb.end() ? format_number(ib->second) : "-") << " | ";
    if (ia != fa.end() && ib != fb.end() && ia->second != 0.0) {
      s << format_number(ib->second / ia->second);
    }
    s << " |\n";
  }
  const json ga = evaluate_goals(a), gb = evaluate_goals(b);
  s << "\n| goal | a | b |\n|---|---|---|\n";
  const auto met = [](const json& g) {
    if (g.contains("invalid")) return std::string("void");
    return g["met"].is_null() ? std::string("not run")
                              : format_number(g["value"].get<double>()) +
                                    (g["met"].get<bool>() ? " (met)" : " (missed)");
  };
  for (std::size_t i = 0; i < ga.size(); ++i) {
    s << "| " << ga[i]["id"].get<std::string>() << " | " << met(ga[i]) << " | " << met(gb[i])
      << " |\n";
  }
  return s.str();
}

}  // namespace gyrogate::bench
