// gyrocal: the calibration tool. Simulates gyros and turntables, trains compensation models from

#include "base/number_text.hpp"
// turntable recordings, compares them with the paper's baselines, analyses Allan variance.
//   gyrocal simulate | train | evaluate | allan | bias | plateaus | report | demo   (--help on
//   each)
#include <signal.h>  // NOLINT(modernize-deprecated-headers): sigaction

#include <unistd.h>  // isatty

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <iostream>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "calib/allan_analysis.hpp"
#include "calib/allan_curve_output.hpp"
#include "calib/allan_table.hpp"
#include "calib/demo.hpp"
#include "calib/experiment.hpp"
#include "calib/frame_stream.hpp"
#include "calib/gyro_model_training.hpp"
#include "calib/lead_response_report.hpp"
#include "calib/model_evaluation.hpp"
#include "calib/plateau_detection.hpp"
#include "calib/recording_file.hpp"
#include "calib/report.hpp"
#include "calib/results_table.hpp"
#include "calib/simulate_command.hpp"
#include "calib/simulator.hpp"
#include "calib/static_recording.hpp"
#include "calib/stream_loop.hpp"
#include "calib/turntable_plan.hpp"
#include "model/model_file.hpp"
#include "protocol/frame_presets.hpp"

namespace fs = std::filesystem;
using namespace gyrogate;
using namespace gyrogate::calib;

namespace {

int fail(const Error& e) {
  std::fprintf(stderr, "gyrocal: error: %s\n", e.message().c_str());
  return 1;
}

// "A:B" -> [A, B)
Expected<std::pair<std::size_t, std::size_t>> parse_range(const std::string& text) {
  const auto colon = text.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    std::size_t used = 0;
    const std::size_t a = std::stoul(text.substr(0, colon), &used);
    const std::string rest = text.substr(colon + 1);
    const std::size_t b = std::stoul(rest, &used);
    if (used != rest.size() || a >= b) throw std::invalid_argument("order");
    return std::pair{a, b};
  } catch (const std::exception&) {
    return Error{text, "expected a sample range FIRST:END with FIRST < END"};
  }
}

std::string stem(const fs::path& p) { return p.stem().string(); }

// The import options (every subcommand that reads recordings).
void add_import_options(CLI::App& app, ReadingOptions& o) {
  app.add_option("--columns", o.columns,
                 "column mapping 'time=NAME,x=NAME,y=NAME,z=NAME,temp=NAME,counter=NAME' "
                 "(header names or #N, 1-based); default: gyrogate's own header")
      ->type_name("MAP");
  app.add_option("--rate-unit", o.rate_unit, "unit of the rate columns: deg/s or rad/s")
      ->capture_default_str();
  app.add_option("--time-unit", o.time_unit, "unit of the time column: s, ms, us or ns")
      ->capture_default_str();
  app.add_option("--from", o.from_s, "read from this time [s after the first sample]");
  app.add_option("--to", o.to_s, "read up to this time [s after the first sample]");
}

// The import options and the checks of a static recording (allan, bias).
void add_reading_options(CLI::App& app, ReadingOptions& o) {
  add_import_options(app, o);
  app.add_option("--rate-hz", o.rate_hz, "sample rate [Hz] instead of 1 / the median time step");
  app.add_option("--gaps", o.gaps,
                 "a gap in the samples: refuse, or split (analyse the longest part without one)")
      ->capture_default_str();
  app.add_flag("--allow-motion", o.allow_motion, "analyse a recording that is not static");
}

// Options shared by train and evaluate: which recordings, which rows train and test.
struct DataOptions {
  std::vector<std::string> recordings;
  std::vector<std::string> holdouts;
  std::vector<std::string> calibration_runs;
  std::optional<double> reference_rate_dps;
  std::string reference_axes;  // --reference x=RATE,y=RATE,z=RATE
  std::size_t train_first = 100;
  std::string train_range, test_range;
  ReadingOptions reading;  // the import options: --columns, units, --from/--to
  std::string plan;        // --plan: a turntable plan applied to each --recording

  void add_to(CLI::App& app) {
    add_import_options(app, reading);
    app.add_option("--plan", plan,
                   "turntable plan (TOML: settle_s, [[segment]] start_s end_s x_dps y_dps z_dps) "
                   "cutting each --recording into its constant-rate segments")
        ->type_name("FILE");
    app.add_option("--recording,-r", recordings,
                   "turntable recording (CSV), PATH or PATH@RATE for a constant rate in deg/s");
    app.add_option("--holdout", holdouts, "test-only recording (e.g. a moving profile)");
    app.add_option("--calibration-run", calibration_runs,
                   "recording whose every row trains our variant only (a rate sweep)");
    app.add_option("--reference-rate", reference_rate_dps,
                   "constant turntable rate [deg/s] of recordings without reference columns");
    app.add_option("--reference", reference_axes,
                   "constant turntable rate per axis, x=RATE,y=RATE,z=RATE [deg/s], of "
                   "recordings without reference columns")
        ->type_name("RATES");
    app.add_option("--train-first", train_first,
                   "the first N samples of each recording train, the rest test (the paper: 100)");
    app.add_option("--train-range", train_range, "train on samples FIRST:END instead");
    app.add_option("--test-range", test_range, "score samples FIRST:END (default: the rest)");
  }
};

// --reference-rate or --reference, for recordings named without @RATES.
Expected<std::optional<AxisRates>> default_reference(const DataOptions& o) {
  if (o.reference_rate_dps && !o.reference_axes.empty()) {
    return Error{"--reference", "and --reference-rate both given: use one of them"};
  }
  if (o.reference_rate_dps) {
    const double v = *o.reference_rate_dps;
    return std::optional<AxisRates>{AxisRates{{v, v, v}}};
  }
  if (o.reference_axes.empty()) return std::optional<AxisRates>{};
  auto r = parse_axis_rates(o.reference_axes, "--reference");
  if (!r) return r.error();
  return std::optional<AxisRates>{r.value()};
}

// A recording for training: gyrogate's own format read strictly, or (with import options) any
// gyro CSV through the column mapping; then the constant reference, if any.
Expected<protocol::Recording> load_training_recording(const RecordingSpec& spec,
                                                      const ReadingOptions& reading) {
  const bool import = !reading.columns.empty() || reading.rate_unit != "deg/s" ||
                      reading.time_unit != "s" || reading.from_s || reading.to_s;
  if (!import) return load_recording(spec);
  auto imported = read_gyro_recording(spec.path.string(), reading);
  if (!imported) return imported.error();
  auto r = to_recording(imported.value(), "training");
  if (!r) return r.error();
  if (!imported.value().has_reference() || !r.value().has_reference) {
    r.value().has_reference = false;
    r.value().ref_x_dps.clear();
    r.value().ref_y_dps.clear();
    r.value().ref_z_dps.clear();
  }
  if (spec.reference) {
    if (auto s = apply_constant_reference(r.value(), *spec.reference, spec.path.string()); !s) {
      return s.error();
    }
  }
  return r;
}

struct LoadedData {
  std::deque<protocol::Recording> recordings;  // stable storage for ConditionInput pointers
  std::vector<ConditionInput> conditions;
};

Expected<LoadedData> load_data(const DataOptions& o) {
  LoadedData d;
  const std::size_t total = o.recordings.size() + o.holdouts.size() + o.calibration_runs.size();
  if (total == 0) return Error{"--recording", "is required (or --holdout, --calibration-run)"};
  std::optional<TurntablePlan> plan;
  if (!o.plan.empty()) {
    auto text = load_text(o.plan);
    if (!text) return text.error();
    auto parsed = parse_turntable_plan(text.value(), o.plan);
    if (!parsed) return parsed.error();
    plan = std::move(parsed).value();
  }
  std::optional<std::pair<std::size_t, std::size_t>> train_range, test_range;
  if (!o.train_range.empty()) {
    auto r = parse_range(o.train_range);
    if (!r) return Error{"--train-range " + r.error().where, r.error().what};
    train_range = r.value();
  }
  if (!o.test_range.empty()) {
    auto r = parse_range(o.test_range);
    if (!r) return Error{"--test-range " + r.error().where, r.error().what};
    test_range = r.value();
  }
  for (std::size_t i = 0; i < total; ++i) {
    const std::size_t n_main = o.recordings.size(), n_hold = o.holdouts.size();
    const bool holdout = i >= n_main && i < n_main + n_hold;
    const bool calibration = i >= n_main + n_hold;
    const std::string& text = calibration ? o.calibration_runs[i - n_main - n_hold]
                              : holdout   ? o.holdouts[i - n_main]
                                          : o.recordings[i];
    auto spec = parse_recording_spec(text);
    if (!spec) return spec.error();
    if (!spec.value().reference) {
      auto given = default_reference(o);
      if (!given) return given.error();
      spec.value().reference = given.value();
    }
    auto rec = load_training_recording(spec.value(), o.reading);
    if (!rec) return rec.error();
    // The pieces this recording gives: itself, or with --plan each segment of a main recording.
    std::vector<std::pair<std::string, protocol::Recording>> pieces;
    if (plan && !holdout && !calibration) {
      auto runs = apply_turntable_plan(rec.value(), *plan, text);
      if (!runs) return runs.error();
      for (PlannedRun& run : runs.value()) {
        pieces.emplace_back(stem(spec.value().path) + "_" + run.name, std::move(run.recording));
      }
    } else {
      pieces.emplace_back(stem(spec.value().path), std::move(rec).value());
    }
    for (auto& [name, piece] : pieces) {
      if (!d.recordings.empty() && piece.axis_count() != d.recordings.front().axis_count()) {
        return Error{text, "has " + std::to_string(piece.axis_count()) + " axes, the first " +
                               "recording " + std::to_string(d.recordings.front().axis_count()) +
                               ": all recordings need the same axes"};
      }
      if (!piece.has_reference) {
        return Error{text,
                     "has no reference columns: give PATH@RATE, PATH@x=RATE,y=RATE,z=RATE, "
                     "--reference-rate, --reference or --plan"};
      }
      d.recordings.push_back(std::move(piece));
      const protocol::Recording& r = d.recordings.back();
      ConditionInput c{name, &r, 0, 0, 0, r.size()};
      if (calibration) {
        c.train_end = r.size();
        c.calibration_only = true;
        d.conditions.push_back(c);
        continue;
      }
      if (!holdout) {
        c.train_begin = train_range ? train_range->first : 0;
        c.train_end = train_range ? train_range->second : std::min(o.train_first, r.size());
        c.test_begin = c.train_end;
      }
      if (test_range) {
        c.test_begin = test_range->first;
        c.test_end = test_range->second;
      }
      d.conditions.push_back(c);
    }
  }
  return d;
}

struct TrainingOptions {
  std::uint64_t seed = 1;
  std::optional<int> iterations;  // default: the paper's 100 (ours v2: its trainer's 30)
  std::optional<int> swarm;       // default: the paper's 20
  int delay_taps = 8;
  int threads = 0;

  void add_to(CLI::App& app) {
    app.add_option("--seed", seed, "seed of the particle swarm and of the hidden layers");
    app.add_option("--iterations", iterations,
                   "PSO iterations (default: the paper's 100; ours v2 in train: 30)");
    app.add_option("--swarm", swarm, "PSO swarm size (the paper: 20)");
    app.add_option("--delay-taps", delay_taps, "delay-line length of our variant")
        ->check(CLI::Range(1, 64));
    app.add_option("--threads", threads, "PSO threads (0: all cores)");
  }
  ExperimentOptions experiment() const {
    ExperimentOptions e;
    e.seed = seed;
    e.pso_iterations = iterations.value_or(100);
    e.swarm_size = swarm.value_or(20);
    e.ours_delay_taps = delay_taps;
    e.threads = threads;
    return e;
  }
};

Expected<Method> parse_method(const std::string& name) {
  for (Method m : {Method::kImprovedElm, Method::kStandardElm, Method::kOurs}) {
    if (name == method_key(m)) return m;
  }
  return Error{"--method", "unknown method '" + name + "' (known: improved_elm, elm, ours)"};
}

// ---- simulate ---------------------------------------------------------------------------------

// Where `simulate` sends frames instead of (or besides) writing a CSV file.
struct StreamRequest {
  std::string device;  // --stream: an existing tty
  std::string link;    // --pty: the symlink to a pty created here
  std::string format;  // frame preset
  std::uint32_t baud_bps = 921'600;
  bool realtime = false;
  bool repeat = false;
  double reader_timeout_s = 0.0;  // 0: wait for a reader for ever

  [[nodiscard]] bool active() const { return !device.empty() || !link.empty(); }
};

// Set by SIGINT and SIGTERM while streaming; the stream loop and its waits look at it.
std::atomic<bool> g_stop_streaming{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler stores to it");

extern "C" void on_stop_signal(int /*signal*/) { g_stop_streaming.store(true); }

// Handlers without SA_RESTART, so a blocked poll() or clock_nanosleep() returns with EINTR.
Status install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  for (const int signal_number : {SIGINT, SIGTERM}) {
    if (::sigaction(signal_number, &action, nullptr) != 0) {
      return Error{"sigaction", "cannot install the SIGINT/SIGTERM handler"};
    }
  }
  return Done{};
}

int run_stream(const protocol::Recording& recording, double fs_hz, const StreamRequest& request) {
  std::string preset_error;
  const auto layout = protocol::find_frame_preset(request.format, &preset_error);
  if (!layout) return fail(Error{"--format", preset_error});
  auto frames = RecordingFrames::make(recording, *layout);
  if (!frames) return fail(frames.error());
  if (auto s = install_stop_handlers(); !s) return fail(s.error());

  auto stream = request.link.empty() ? FrameStream::open_tty(request.device, request.baud_bps)
                                     : FrameStream::create_pty(request.link);
  if (!stream) return fail(stream.error());
  if (stream.value().is_pty()) {
    std::printf("gyrocal: streaming on %s (%s)\n", stream.value().path().c_str(),
                stream.value().slave_path().c_str());
  }
  std::fflush(stdout);

  WaitOptions wait;
  wait.stop = &g_stop_streaming;
  if (request.reader_timeout_s > 0) {
    wait.stall_timeout = std::chrono::milliseconds(
        static_cast<std::int64_t>(std::ceil(request.reader_timeout_s * 1000.0)));
  }
  FrameStreamOutput output(stream.value(), wait);
  MonotonicClock clock;
  StreamLoopOptions options;
  if (request.realtime) options.rate_hz = fs_hz;
  options.repeat = request.repeat;
  auto totals = stream_frames(frames.value(), output, clock, options, &g_stop_streaming);
  stream.value().close();  // removes the link before the last words
  if (!totals) return fail(totals.error());
  const StreamTotals& t = totals.value();
  if (t.saturated_frames > 0) {
    std::fprintf(stderr,
                 "gyrocal: warning: %llu frames had a value beyond the range of %s (clamped)\n",
                 static_cast<unsigned long long>(t.saturated_frames), request.format.c_str());
  }
  std::fprintf(stderr, "gyrocal: streamed %llu frames (%llu bytes) in %.3f s\n",
               static_cast<unsigned long long>(t.frames), static_cast<unsigned long long>(t.bytes),
               std::chrono::duration<double>(t.elapsed).count());
  return 0;
}

int run_simulate(const SimulateRequest& request, const std::string& out,
                 const StreamRequest& stream) {
  if (!stream.active() && out.empty()) {
    return fail(Error{"--out",
                      "is required: a directory (--scenario paper, heldout) or a CSV file, "
                      "unless the frames go to --stream or --pty"});
  }
  auto simulated = simulate_request(request);
  if (!simulated) return fail(simulated.error());
  const SimulationOutput& sim = simulated.value();
  if (sim.is_set) {
    if (stream.active()) {
      return fail(Error{stream.link.empty() ? "--stream" : "--pty",
                        "streams one recording, not the set of --scenario " + sim.scenario +
                            ": use --scenario constant or static (or any one recording)"});
    }
    std::error_code ec;
    fs::create_directories(out, ec);
    if (ec) return fail(Error{out, "cannot create the directory: " + ec.message()});
    for (const ScenarioRecording& r : sim.recordings) {
      const fs::path path = fs::path(out) / (r.name + ".csv");
      if (auto s = save_recording(path, r.recording); !s) return fail(s.error());
      std::printf("%s: %zu samples (%zu for training)\n", path.c_str(), r.recording.size(),
                  r.training_samples);
    }
    return 0;
  }
  const protocol::Recording& recording = sim.recordings.front().recording;
  if (!out.empty()) {
    if (auto s = save_recording(out, recording); !s) return fail(s.error());
    std::printf("%s: %zu samples at %g Hz, scenario %s, gyro preset %s\n", out.c_str(),
                recording.size(), request.sample_rate_hz, sim.scenario.c_str(),
                request.preset.c_str());
  }
  if (stream.active()) return run_stream(recording, request.sample_rate_hz, stream);
  return 0;
}

// ---- train ------------------------------------------------------------------------------------

// Ours v2 (the default): one schema-2 model for the gyro (calib/gyro_model_training.hpp).
int run_train_gyro_model(const LoadedData& data, const TrainingOptions& t,
                         GyroModelTrainingOptions o, const std::string& out) {
  o.seed = t.seed;
  o.iterations = t.iterations;
  o.swarm = t.swarm;
  o.threads = t.threads;
  auto trained = train_gyro_model_file(data.conditions, o);
  if (!trained) return fail(trained.error());
  const model::training::GyroTrainReport& r = trained.value();
  const model::GyroModelFile& file = r.file;
  std::string lead = "none";
  if (!file.model.lead.is_identity()) {
    lead = std::to_string(file.model.lead.taps) + " taps on";
    for (std::size_t a = 0; a < file.axis_names.size(); ++a) {
      if (r.lead && r.lead->kept[a]) lead += " " + file.axis_names[a];
    }
  }
  std::printf(
      "ours v2, %zu axes, %llu training samples; lead filter: %s; linear stage: bias degree %d\n",
      file.axis_names.size(), static_cast<unsigned long long>(file.training.samples), lead.c_str(),
      file.model.linear.bias_degree);
  for (std::size_t a = 0; a < file.axis_names.size(); ++a) {
    const auto& residual = file.model.residual[a];
    std::string what = "no residual network";
    if (residual) {
      const model::ElmModel& e = residual->elm;
      what = "residual ELM L = " + std::to_string(e.hidden_neurons()) +
             ", a = " + format_number("%.4g", e.activation.a) +
             ", b = " + format_number("%.4g", e.activation.b) +
             ", c = " + format_number("%.4g", e.activation.c) +
             ", inputs: " + residual->inputs.describe(file.axis_names);
    }
    std::printf(
        "axis %s: %s; training MSE %.3g (deg/s)^2 (lead filter and linear stage alone %.3g)\n",
        file.axis_names[a].c_str(), what.c_str(), r.training_error[a].mse,
        r.linear_training_error[a].mse);
  }
  // What the lead filter does to a servo loop (the contracts of model/training/lead_response),
  // and why an axis whose lag was identified keeps the identity.
  model::training::ResponseContracts contracts;
  contracts.max_error_over_raw = o.lead_max_error_over_raw;
  std::fputs(lead_response_text(file.model.lead, file.axis_names, contracts).c_str(), stdout);
  if (r.lead) {
    for (std::size_t a = 0; a < file.axis_names.size(); ++a) {
      if (!r.lead->kept[a] && !file.model.lead.sensor[a].none()) {
        std::printf("axis %s: lead filter the identity: %s\n", file.axis_names[a].c_str(),
                    r.lead->why[a].c_str());
      }
    }
  }
  if (file.trained_only_on_constant_rates) {
    std::fprintf(stderr,
                 "gyrocal: warning: the training recordings hold only constant rates: the model "
                 "has never seen motion (its file says so: trained_only_on_constant_rates)\n");
  }
  if (auto s = save_text(out, model::to_json(file)); !s) return fail(s.error());
  std::printf("model file: %s (schema 2)\n", out.c_str());
  return 0;
}

int run_train(const DataOptions& data_options, const TrainingOptions& t, const std::string& method,
              const GyroModelTrainingOptions& ours, const std::string& out) {
  // "ours" is v2; the schema-1 methods keep their experiment keys, ours v1 as "ours_v1".
  std::optional<Method> per_axis;
  if (method == "ours_v1") {
    per_axis = Method::kOurs;
  } else if (method != "ours") {
    auto m = parse_method(method);
    if (!m || m.value() == Method::kOurs) {
      return fail(Error{
          "--method", "unknown method '" + method + "' (known: ours, ours_v1, improved_elm, elm)"});
    }
    per_axis = m.value();
  }
  auto data = load_data(data_options);
  if (!data) return fail(data.error());
  if (!per_axis) return run_train_gyro_model(data.value(), t, ours, out);
  const auto print_axis = [](std::size_t axis, const model::training::TrainReport& report) {
    const model::ElmModel& e = report.model;
    std::printf(
        "axis %s: %s, L = %d, a = %.6g, b = %.6g, c = %.6g, %d taps; training MAE %.3g "
        "deg/s, MSE %.3g (deg/s)^2 on %lld samples\n",
        std::string(axis_name(axis)).c_str(), report.summary.method.c_str(), e.hidden_neurons(),
        e.activation.a, e.activation.b, e.activation.c, e.layout.delay_taps,
        report.training_error.mae, report.training_error.mse,
        static_cast<long long>(report.summary.samples));
  };
  // Every axis of the recordings (load_data checked that they all have the same).
  auto trained = train_model_file(*per_axis, data.value().conditions, t.experiment(), print_axis);
  if (!trained) return fail(trained.error());
  const model::AxisModelFile& file = trained.value();
  if (auto s = save_text(out, model::to_json(file)); !s) return fail(s.error());
  std::printf("model file: %s\n", out.c_str());
  return 0;
}

// ---- evaluate ---------------------------------------------------------------------------------

// evaluate --model: a trained model file (schema 1 or 2) scored on the recordings' test rows.
int run_evaluate_model(const DataOptions& data_options, const std::string& model_path,
                       const std::string& format_name, const std::string& out) {
  if (format_name != "markdown" && format_name != "json") {
    return fail(Error{"--format", "with --model: markdown or json, got '" + format_name + "'"});
  }
  auto text = load_text(model_path);
  if (!text) return fail(text.error());
  auto model = parse_any_model_file(text.value());
  if (!model) return fail(Error{model_path + ": " + model.error().where, model.error().what});
  auto data = load_data(data_options);
  if (!data) return fail(data.error());
  auto results = evaluate_model_file(model.value(), data.value().conditions);
  if (!results) return fail(results.error());
  std::string table =
      format_name == "json"
          ? model_evaluation_json(model_path, model.value().schema_version(), results.value())
          : model_evaluation_markdown(results.value());
  // A schema-2 model's dynamics on the sensor its training identified.
  if (const auto& gyro = model.value().gyro) {
    if (format_name == "json") {
      nlohmann::json j = nlohmann::json::parse(table);
      j["dynamics"] = lead_response_json(gyro->model.lead, gyro->axis_names);
      table = j.dump(2) + "\n";
    } else {
      table += "\nDynamics of the lead filter on the identified sensor (ours / raw):\n\n" +
               lead_response_markdown(gyro->model.lead, gyro->axis_names);
    }
  }
  if (out.empty()) {
    std::fputs(table.c_str(), stdout);
  } else if (auto s = save_text(out, table); !s) {
    return fail(s.error());
  }
  return 0;
}

int run_evaluate(const DataOptions& data_options, const TrainingOptions& t,
                 const std::string& format_name, const std::string& out,
                 const std::string& save_model, const std::string& model_method) {
  TableFormat format{};
  if (!parse_table_format(format_name, &format)) {
    return fail(
        Error{"--format", "unknown format '" + format_name + "' (known: markdown, csv, json)"});
  }
  auto method = parse_method(model_method);
  if (!method) return fail(method.error());
  auto data = load_data(data_options);
  if (!data) return fail(data.error());
  auto result = run_experiment(data.value().conditions, t.experiment());
  if (!result) return fail(result.error());
  const std::string text = format_results(result.value(), format);
  if (out.empty()) {
    std::fputs(text.c_str(), stdout);
  } else if (auto s = save_text(out, text); !s) {
    return fail(s.error());
  }
  if (!save_model.empty()) {
    if (auto s =
            save_text(save_model, model::to_json(model_file_of(result.value(), method.value())));
        !s) {
      return fail(s.error());
    }
  }
  return 0;
}

// ---- allan, bias: static recordings through the shared reading options ------------------------

// What the output says about the recording: the facts of `gyrocal allan` and `gyrocal bias`.
nlohmann::json recording_facts(const std::string& path, const StaticRecording& s) {
  const ImportedRecording& r = s.recording;
  nlohmann::json f;
  f["file"] = path;
  f["samples"] = r.size();
  f["duration_s"] = r.time_s.back() - r.time_s.front();
  f["sample_rate_hz"] = s.timing.sample_rate_hz;
  f["sample_rate_from"] = s.timing.rate_given ? "--rate-hz" : "1 / median time step";
  f["median_step_s"] = s.timing.median_step_s;
  f["jitter_rms_s"] = s.timing.jitter_rms_s;
  f["jitter_max_s"] = s.timing.jitter_max_s;
  f["gaps"] = s.timing.gaps.size();
  std::string axes;
  for (std::size_t a = 0; a < 3; ++a) {
    if (r.has_axis[a]) axes += (axes.empty() ? "" : ",") + std::string(axis_name(a));
  }
  f["axes"] = axes;
  return f;
}

// --model of allan and bias: a model file of either schema.
Expected<std::optional<AnyModelFile>> load_model_option(const std::string& model_path) {
  if (model_path.empty()) return std::optional<AnyModelFile>{};
  auto text = load_text(model_path);
  if (!text) return text.error();
  auto parsed = parse_any_model_file(text.value());
  if (!parsed) return Error{model_path + ": " + parsed.error().where, parsed.error().what};
  return std::optional<AnyModelFile>{std::move(parsed).value()};
}

// The static recording of allan and bias and the optional --model, read and checked together:
// a model needs the temperature column, and the recording's axes must be x, y(, z) in order.
// `compensated` holds, per axis of has_axis, the rates after the model (empty without one).
struct StaticInputs {
  std::optional<AnyModelFile> model;
  StaticRecording recording;
  std::array<std::vector<double>, 3> compensated;
};

Expected<StaticInputs> read_static_inputs(const std::string& recording,
                                          const ReadingOptions& reading,
                                          const std::string& model_path) {
  auto model = load_model_option(model_path);
  if (!model) return model.error();
  auto read = read_static_recording(recording, reading);
  if (!read) return read.error();
  if (model.value() && read.value().recording.temp_degC.empty()) {
    return Error{recording, "--model needs the temperature column (--columns temp=...)"};
  }
  StaticInputs in{std::move(model).value(), std::move(read).value(), {}};
  if (in.model) {
    const ImportedRecording& r = in.recording.recording;
    std::vector<std::vector<double>> raw;
    for (std::size_t a = 0; a < 3 && r.has_axis[a]; ++a) raw.push_back(r.rate_dps[a]);
    for (std::size_t a = raw.size(); a < 3; ++a) {
      if (r.has_axis[a]) {
        return Error{recording, "--model needs the axes x, y(, z) in order; axis " +
                                    std::string(axis_name(a)) + " follows a missing one"};
      }
    }
    std::vector<std::string> raw_axes;
    // An imported CSV carries no accelerometer columns: residuals that take them are skipped.
    auto c = compensate_axes(*in.model, raw, r.temp_degC, {}, &raw_axes);
    if (!c) return Error{model_path + ": " + c.error().where, c.error().what};
    for (const std::string& axis : raw_axes) {
      // As the gateway: an axis without a model is passed raw, with a warning.
      std::fprintf(stderr,
                   "gyrocal: warning: model file %s has no model for axis %s: %s is analysed "
                   "uncompensated (after = before), as the gateway publishes it\n",
                   model_path.c_str(), axis.c_str(), axis.c_str());
    }
    for (std::size_t a = 0; a < c.value().size(); ++a) in.compensated[a] = std::move(c.value()[a]);
  }
  return in;
}

int run_allan(const std::string& recording, const ReadingOptions& reading,
              const std::string& model_path, const std::string& spacing,
              std::optional<double> max_tau_s, const std::string& format) {
  if (format != "markdown" && format != "csv" && format != "json") {
    return fail(Error{"--format", "unknown format '" + format + "' (known: markdown, csv, json)"});
  }
  AllanOptions options;
  if (spacing == "log") {
    options.spacing = ClusterSpacing::kLogarithmic;
  } else if (spacing != "octave") {
    return fail(Error{"--spacing", "unknown spacing '" + spacing + "' (known: octave, log)"});
  }
  if (max_tau_s) {
    if (!std::isfinite(*max_tau_s) || *max_tau_s <= 0.0) {
      return fail(Error{"--max-tau", "is " + format_number("%g", *max_tau_s) +
                                         "; the longest cluster time must be finite and > 0 s"});
    }
    options.max_tau_s = max_tau_s;
  }
  auto inputs = read_static_inputs(recording, reading, model_path);
  if (!inputs) return fail(inputs.error());
  const std::optional<AnyModelFile>& model = inputs.value().model;
  const StaticRecording& s = inputs.value().recording;
  const ImportedRecording& r = s.recording;
  const double fs_hz = s.timing.sample_rate_hz;
  std::vector<AllanSeriesResult> results;
  std::vector<AllanComparison> table3;
  for (std::size_t a = 0; a < 3; ++a) {
    if (!r.has_axis[a]) continue;
    const std::string name(axis_name(a));
    const std::vector<double>& raw = r.rate_dps[a];
    auto before = analyse_allan(raw, fs_hz, options);
    if (!before) {
      return fail(
          Error{recording + " axis " + name + ": " + before.error().where, before.error().what});
    }
    results.push_back({name, "raw", before.value()});
    std::optional<AllanAnalysis> after;
    if (model.has_value()) {
      auto c = analyse_allan(inputs.value().compensated[a], fs_hz, options);
      if (!c) return fail(Error{recording + " axis " + name + " compensated", c.error().what});
      after = c.value();
      results.push_back({name, "compensated", c.value()});
    }
    const AllanAnalysis& b = before.value();
    const AllanAnalysis& f = after ? *after : b;
    if (b.fit && f.fit) {
      table3.push_back({name, b.curve, f.curve, *b.fit, *f.fit, b.slope, f.slope});
    }
  }
  for (const std::string& note : s.notes) std::fprintf(stderr, "gyrocal: note: %s\n", note.c_str());
  if (!model.has_value()) {
    std::fprintf(stderr, "gyrocal: note: no --model: only the raw rates are analysed\n");
  }
  std::fprintf(stderr, "gyrocal: %s: %zu samples at %.6g Hz (%s)\n", recording.c_str(), r.size(),
               fs_hz, s.timing.rate_given ? "--rate-hz" : "1 / median time step");
  const nlohmann::json facts = recording_facts(recording, s);
  if (format == "csv") {
    std::fputs(allan_curve_csv(results).c_str(), stdout);
  } else if (format == "json") {
    nlohmann::json doc = allan_curve_json(facts, results);
    if (!table3.empty()) doc["table3"] = nlohmann::json::parse(allan_table_json(table3));
    std::fputs((doc.dump(2) + "\n").c_str(), stdout);
  } else {
    std::string text =
        "# Allan deviation of " + recording + "\n\n" + allan_curve_markdown(facts, results);
    if (!table3.empty()) {
      text += "\n## Table 3: before and after";
      text += model.has_value() ? "\n\n" : " (no --model: 'after' repeats 'before')\n\n";
      text += allan_table_markdown(table3);
    }
    std::fputs(text.c_str(), stdout);
  }
  return 0;
}

int run_bias(const std::string& recording, const ReadingOptions& reading,
             const std::string& model_path) {
  auto inputs = read_static_inputs(recording, reading, model_path);
  if (!inputs) return fail(inputs.error());
  const std::optional<AnyModelFile>& model = inputs.value().model;
  const StaticRecording& s = inputs.value().recording;
  const ImportedRecording& r = s.recording;
  for (const std::string& note : s.notes) std::fprintf(stderr, "gyrocal: note: %s\n", note.c_str());
  const double fs_hz = s.timing.sample_rate_hz;
  const double duration_s = static_cast<double>(r.size()) / fs_hz;
  std::printf("# gyrocal bias: %s, %zu samples, %.6g s at %.6g Hz (%s)\n", recording.c_str(),
              r.size(), duration_s, fs_hz,
              s.timing.rate_given ? "--rate-hz" : "1 / median time step");
  std::printf("# the rate %s; uncertainty: 1 sigma, the Allan deviation at tau = %.6g s\n",
              model.has_value() ? "after --model's compensation" : "as recorded (raw)", duration_s);
  std::string toml = "[model]\n", registers;
  static constexpr std::array<int, 3> kHolding = {10, 11, 22};
  for (std::size_t a = 0; a < 3; ++a) {
    if (!r.has_axis[a]) continue;
    const std::string name(axis_name(a));
    const std::vector<double>& rate =
        model.has_value() ? inputs.value().compensated[a] : r.rate_dps[a];
    long double sum = 0.0L;
    for (double v : rate) sum += v;
    const double bias = static_cast<double>(sum / static_cast<long double>(rate.size()));
    auto a_result = analyse_allan(rate, fs_hz);
    if (!a_result) return fail(Error{recording + " axis " + name, a_result.error().message()});
    const AllanAnalysis& an = a_result.value();
    double sd = 0.0;
    std::string how;
    if (an.fit) {
      sd = std::sqrt(model_allan_variance(an.fit->coefficients, duration_s));
      how = "the fitted curve";
    } else {
      sd = an.confidence.back().interval.high;
      how = "the upper bound of the longest cluster time (no fit: " + an.fit_note + ")";
    }
    std::printf("# %s: bias %.6f deg/s +- %.6f deg/s (from %s)\n", name.c_str(), bias, sd,
                how.c_str());
    const double steps = std::round(bias / 0.0001);
    if (std::abs(steps) > 32767) {
      return fail(Error{recording + " axis " + name,
                        "bias " + std::to_string(bias) +
                            " deg/s is beyond the trim's range +-3.2767 deg/s (model.bias_trim_" +
                            name + "_dps)"});
    }
    char line[160];
    std::snprintf(line, sizeof line, "bias_trim_%s_dps = %.4f\n", name.c_str(), steps * 0.0001);
    toml += line;
    std::snprintf(line, sizeof line, "#   holding %d (bias_trim_%s_dps) = %d\n", kHolding[a],
                  name.c_str(), static_cast<int>(steps));
    registers += line;
  }
  std::printf("%s# Modbus holding registers to write (int16, steps of 0.0001 deg/s):\n%s",
              toml.c_str(), registers.c_str());
  return 0;
}

// ---- plateaus ----------------------------------------------------------------------------------

int run_plateaus(const std::string& recording, const ReadingOptions& reading, double settle_s,
                 double min_duration_s) {
  auto read = read_gyro_recording(recording, reading);
  if (!read) return fail(read.error());
  const ImportedRecording& r = read.value();
  auto timing = check_timing(r, reading.rate_hz);
  if (!timing) return fail(timing.error());
  std::array<std::span<const double>, 3> rates;
  for (std::size_t a = 0; a < 3; ++a) {
    if (r.has_axis[a]) rates[a] = r.rate_dps[a];
  }
  PlateauOptions options;
  options.min_duration_s = min_duration_s;
  const std::vector<Plateau> found =
      detect_plateaus(r.time_s, rates, timing.value().sample_rate_hz, options);
  for (const Plateau& p : found) {
    std::string means;
    for (std::size_t a = 0; a < 3; ++a) {
      if (!p.mean_dps[a]) continue;
      char text[64];
      std::snprintf(text, sizeof text, " %s %.4f", std::string(axis_name(a)).c_str(),
                    *p.mean_dps[a]);
      means += text;
    }
    std::fprintf(stderr, "gyrocal: plateau %.3f .. %.3f s:%s deg/s (raw)\n", p.start_s, p.end_s,
                 means.c_str());
  }
  if (found.empty())
    return fail(Error{recording,
                      "has no plateau of " + format_number("%g", min_duration_s) + " s or longer"});
  std::fputs(plateaus_as_plan(found, settle_s, recording).c_str(), stdout);
  return 0;
}

// ---- report ------------------------------------------------------------------------------------

int run_report(const DataOptions& data_options, const TrainingOptions& t,
               const std::string& static_recording, const std::string& model_path,
               const std::string& out) {
  // --model: a schema-2 model whose lead filter's dynamics the report draws (section 6).
  std::optional<model::GyroModelFile> gyro_model;
  if (!model_path.empty()) {
    auto text = load_text(model_path);
    if (!text) return fail(text.error());
    auto any = parse_any_model_file(text.value());
    if (!any) return fail(Error{model_path + ": " + any.error().where, any.error().what});
    if (!any.value().gyro) {
      return fail(Error{"--model", model_path + " is a schema-1 model (one per axis, no lead "
                                                "filter): the report's dynamics need schema 2"});
    }
    gyro_model = std::move(any.value().gyro);
  }
  auto data = load_data(data_options);
  if (!data) return fail(data.error());
  ExperimentOptions eo = t.experiment();
  eo.keep_series = true;
  auto result = run_experiment(data.value().conditions, eo);
  if (!result) return fail(result.error());
  ReportInputs in;
  in.title = "gyrogate calibration report";
  in.experiment = &result.value();
  if (gyro_model) {
    in.lead = &gyro_model->model.lead;
    in.lead_axis_names = gyro_model->axis_names;
  }
  for (const ConditionInput& c : data.value().conditions) {
    if (c.calibration_only) continue;
    in.recordings.push_back(c.recording);
    in.test_begin.push_back(c.test_begin);
  }
  protocol::Recording still;
  if (!static_recording.empty()) {
    auto spec = parse_recording_spec(static_recording);
    if (!spec) return fail(spec.error());
    auto rec = load_recording(spec.value());
    if (!rec) return fail(rec.error());
    still = std::move(rec).value();
    auto fs_hz = sample_rate_hz(still);
    if (!fs_hz) return fail(fs_hz.error());
    const model::AxisModelFile improved = model_file_of(result.value(), Method::kImprovedElm);
    for (std::size_t axis = 0; axis < std::min(still.axis_count(), improved.axes.size()); ++axis) {
      const auto& raw = still.raw_dps(axis);
      auto c = compare_allan(std::string(axis_name(axis)), raw,
                             compensate_series(improved.axes[axis], raw, still.temp_degC),
                             fs_hz.value());
      if (!c) return fail(c.error());
      in.allan.push_back(std::move(c).value());
    }
    in.allan_source = static_recording + "; after = the improved ELM (the paper's model)";
  }
  auto html = render_report_html(in);
  if (!html) return fail(html.error());
  if (auto s = save_text(out, html.value()); !s) return fail(s.error());
  std::printf("report: %s\n", out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gyrocal: simulate, train, evaluate and analyse MEMS gyro compensation models"};
  app.require_subcommand(1);

  auto* sim = app.add_subcommand(
      "simulate", "simulate a gyro on a turntable, write CSV and/or stream its frames");
  SimulateRequest sim_request;
  std::string sim_out;
  StreamRequest stream;
  sim->add_option("--scenario", sim_request.scenario,
                  "paper (the paper's runs, into a directory), constant, static (0 deg/s), "
                  "profile, plan, calibration, heldout (all, into a directory), heldout-sine-1hz, "
                  "heldout-sine-10hz, heldout-steps, heldout-chirp, heldout-ramp, "
                  "heldout-one-axis, heldout-two-axes, heldout-outside-range, "
                  "heldout-thermal-ramp, heldout-shocks, heldout-vibration-60hz, "
                  "heldout-vibration-120hz, heldout-vibration-200hz, heldout-broadband "
                  "(default: plan with --plan, profile with --profile*, else paper)");
  sim->add_option("--preset", sim_request.preset, "gyro error preset: paper, stim300, mpu6000");
  sim->add_option("--rate", sim_request.rate_dps,
                  "turntable rate [deg/s] of the constant scenario");
  sim->add_option("--samples", sim_request.samples,
                  "samples of the constant/static/profile scenario");
  sim->add_option("--seconds", sim_request.seconds, "duration [s] instead of --samples");
  sim->add_option("--rate-hz", sim_request.sample_rate_hz, "sample rate [Hz]")
      ->check(CLI::PositiveNumber);
  sim->add_option("--seed", sim_request.seed, "simulation seed");
  sim->add_option("--profile", sim_request.profile_all,
                  "rate profile of every axis, a TOML value: -20 or '{kind = \"sine\", "
                  "amplitude_dps = 5, frequency_hz = 1}' (docs/formats.md)")
      ->type_name("TOML");
  sim->add_option("--profile-x", sim_request.profile_x, "rate profile of x (over --profile)")
      ->type_name("TOML");
  sim->add_option("--profile-y", sim_request.profile_y, "rate profile of y (over --profile)")
      ->type_name("TOML");
  sim->add_option("--profile-z", sim_request.profile_z, "rate profile of z (over --profile)")
      ->type_name("TOML");
  sim->add_option("--temperature", sim_request.temperature,
                  "sensor temperature of constant/static/profile, a TOML value: 40 or '{kind = "
                  "\"ramp\", from_degC = 5, to_degC = 45, degC_per_min = 2}' (default: the "
                  "preset's warm-up)")
      ->type_name("TOML");
  sim->add_option("--plan", sim_request.plan_path,
                  "simulation plan (TOML segments: duration, per-axis profile, temperature, "
                  "tilt, offset_m, vibration)")
      ->type_name("FILE");
  sim->add_option("--errors", sim_request.errors,
                  "the preset's nonlinear and environmental error terms: all (default), none, "
                  "or a comma-separated list of g_sensitivity, g2_sensitivity, scale_asymmetry, "
                  "cubic, bias_temp_curve, thermal_hysteresis, bias_temp_rate")
      ->type_name("TERMS");
  sim->add_option("--out,-o", sim_out,
                  "output: directory (paper, heldout) or CSV file; optional with --stream/--pty");
  auto* stream_opt =
      sim->add_option(
             "--stream", stream.device,
             "send the frames to this existing tty (serial port or pty slave), raw, at --baud")
          ->type_name("DEVICE");
  auto* pty_opt =
      sim->add_option("--pty", stream.link,
                      "create a pseudo-terminal, link LINK -> /dev/pts/N, send the frames into it")
          ->type_name("LINK");
  stream_opt->excludes(pty_opt);
  std::string preset_list;
  for (const std::string_view n : protocol::frame_preset_names()) {
    preset_list += (preset_list.empty() ? "" : ", ") + std::string(n);
  }
  auto* format_opt =
      sim->add_option("--format", stream.format, "frame preset of the stream: " + preset_list)
          ->type_name("PRESET");
  auto* baud_opt =
      sim->add_option("--baud", stream.baud_bps, "bit rate of --stream (a standard termios rate)")
          ->type_name("BIT/S")
          ->capture_default_str();
  auto* realtime_opt = sim->add_flag("--realtime", stream.realtime,
                                     "pace the frames at --rate-hz (default: as fast as taken)");
  auto* repeat_opt = sim->add_flag(
      "--repeat", stream.repeat, "loop over the recording until SIGINT/SIGTERM (counter goes on)");
  auto* timeout_opt =
      sim->add_option("--reader-timeout", stream.reader_timeout_s,
                      "give up when no reader takes a byte for this long [s] (default: wait)")
          ->type_name("SECONDS")
          ->check(CLI::PositiveNumber);
  sim->footer(
      "Streaming: --stream DEVICE or --pty LINK, with --format PRESET; stops with exit code 0 on\n"
      "SIGINT/SIGTERM and prints 'gyrocal: streamed N frames (B bytes) in S s' to stderr. --pty\n"
      "prints 'gyrocal: streaming on LINK (/dev/pts/N)' first, waits for a reader (nothing is\n"
      "lost while no one reads), and removes LINK at the end. Example:\n"
      "  gyrocal simulate --scenario constant --rate -20 --samples 2000 --pty /tmp/gyro \\\n"
      "      --format stim300_rate --realtime --repeat");

  auto* train = app.add_subcommand("train", "train a compensation model, write the model file");
  DataOptions train_data;
  TrainingOptions train_options;
  std::string train_method_name = "ours", train_out;
  GyroModelTrainingOptions ours_options;  // ours' own options (seed and search: train_options)
  train_data.add_to(*train);
  train_options.add_to(*train);
  train
      ->add_option("--method", train_method_name,
                   "ours (default: one schema-2 model for the gyro), ours_v1 (per-axis "
                   "delay-line ELM), improved_elm (the paper), elm")
      ->capture_default_str();
  train
      ->add_option("--residual-taps", ours_options.rate_taps,
                   "ours: delay taps of each axis' raw rate offered to the residual networks")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  train
      ->add_option("--lead-taps", ours_options.lead_taps,
                   "ours: taps of the lead filter that undoes the sensor's lag (1: none)")
      ->check(CLI::Range(1, model::LeadFilter::kMaxTaps))
      ->capture_default_str();
  train
      ->add_option("--lead-noise-gain", ours_options.lead_max_noise_gain,
                   "ours: bound on the lead filter's white-noise gain (variance out / in)")
      ->check(CLI::Range(1.0, 100.0))
      ->capture_default_str();
  train
      ->add_option("--lead-max-error-over-raw", ours_options.lead_max_error_over_raw,
                   "ours: bound on the compensated error over the raw's at every frequency (1: "
                   "never farther than raw, which leaves the lead filter the identity)")
      ->check(CLI::Range(1.0, 10.0))
      ->capture_default_str();
  train->add_option("--out,-o", train_out, "model file (JSON)")->required();

  auto* eval = app.add_subcommand("evaluate", "compare the methods on MAE/MSE (Table 1)");
  DataOptions eval_data;
  TrainingOptions eval_options;
  std::string format = "markdown", eval_out, save_model, model_method = "ours";
  eval_data.add_to(*eval);
  eval_options.add_to(*eval);
  eval->add_option("--format", format, "markdown, csv or json");
  eval->add_option("--out,-o", eval_out, "write the table here instead of standard output");
  eval->add_option("--save-model", save_model, "also write this method's model file");
  eval->add_option("--model-method", model_method, "method of --save-model");
  std::string eval_model;
  eval->add_option("--model", eval_model,
                   "score this model file (schema 1 or 2) instead of training the methods; "
                   "counts and scores samples in and out of its trained envelope apart")
      ->type_name("FILE");

  auto* allan = app.add_subcommand(
      "allan", "Allan deviation curve with confidence intervals, Q, N, B, K, R (Table 3)");
  std::string allan_recording, allan_model, spacing = "octave", allan_format = "markdown";
  std::optional<double> max_tau;
  ReadingOptions allan_reading;
  allan->add_option("--recording,-r", allan_recording, "recording (CSV) of a static gyro")
      ->required();
  add_reading_options(*allan, allan_reading);
  allan->add_option("--model", allan_model, "model file: also analyse the compensated rate");
  allan->add_option("--spacing", spacing, "cluster times: octave or log (10 per decade)");
  allan->add_option("--max-tau", max_tau, "longest cluster time [s]");
  allan->add_option("--format", allan_format, "markdown, csv (the curve) or json");

  auto* bias = app.add_subcommand(
      "bias", "each axis' bias from a static recording, as TOML trim lines and Modbus values");
  std::string bias_recording, bias_model;
  ReadingOptions bias_reading;
  bias->add_option("--recording,-r", bias_recording, "recording (CSV) of a static gyro")
      ->required();
  add_reading_options(*bias, bias_reading);
  bias->add_option("--model", bias_model, "model file: the bias of the compensated rate");

  auto* plateaus = app.add_subcommand(
      "plateaus", "find the constant-rate plateaus of a turntable run; print them as a --plan");
  std::string plateaus_recording;
  ReadingOptions plateaus_reading;
  double settle_s = 1.0, min_plateau_s = 2.0;
  plateaus->add_option("--recording,-r", plateaus_recording, "recording (CSV) of a turntable run")
      ->required();
  add_import_options(*plateaus, plateaus_reading);
  plateaus->add_option("--rate-hz", plateaus_reading.rate_hz,
                       "sample rate [Hz] instead of 1 / the median time step");
  plateaus->add_option("--settle", settle_s, "settle_s of the plan printed [s]")
      ->capture_default_str();
  plateaus->add_option("--min-duration", min_plateau_s, "shortest plateau [s]")
      ->capture_default_str();

  auto* report = app.add_subcommand("report", "evaluate and write a self-contained HTML report");
  DataOptions report_data;
  TrainingOptions report_options;
  std::string report_static, report_model, report_out = "report.html";
  report_data.add_to(*report);
  report_options.add_to(*report);
  report->add_option("--static", report_static, "static recording for the Allan figure");
  report->add_option("--model", report_model,
                     "schema-2 model whose lead filter's Bode plot and step response to draw");
  report->add_option("--out,-o", report_out, "HTML file");

  auto* demo = app.add_subcommand("demo", "the whole job on simulated data");
  DemoOptions demo_options;
  std::string demo_out = "demo";
  demo->add_option("--out,-o", demo_out, "output directory");
  demo->add_option("--seed", demo_options.seed, "simulation and training seed");
  demo->add_option("--iterations", demo_options.pso_iterations, "PSO iterations (the paper: 100)");
  demo->add_option("--static-seconds", demo_options.static_seconds,
                   "length of the static run for the Allan analysis [s]");
  demo->add_flag("!--no-report", demo_options.report, "skip the HTML report (no gnuplot)");

  CLI11_PARSE(app, argc, argv);
  if (*sim && !stream.active()) {
    for (const CLI::Option* o : {format_opt, baud_opt, realtime_opt, repeat_opt, timeout_opt}) {
      if (o->count() > 0) return fail(Error{o->get_name(), "needs --stream or --pty"});
    }
  }
  if (*sim && stream.active() && format_opt->count() == 0) {
    return fail(Error{"--format", "is required with --stream/--pty: one of " + preset_list});
  }
  if (*sim && pty_opt->count() > 0 && baud_opt->count() > 0) {
    return fail(Error{"--baud", "applies to --stream only (a pty has no bit rate)"});
  }
  if (*allan) {
    return run_allan(allan_recording, allan_reading, allan_model, spacing, max_tau, allan_format);
  }
  if (*bias) return run_bias(bias_recording, bias_reading, bias_model);
  if (*plateaus) return run_plateaus(plateaus_recording, plateaus_reading, settle_s, min_plateau_s);
  if (*report)
    return run_report(report_data, report_options, report_static, report_model, report_out);
  if (*demo) {
    demo_options.out_dir = demo_out;
    demo_options.interactive = isatty(STDOUT_FILENO) == 1;
    auto summary = run_demo(demo_options, std::cout);
    if (!summary) return fail(summary.error());
    return 0;
  }
  if (*sim) {
    return run_simulate(sim_request, sim_out, stream);
  }
  if (*train) {
    return run_train(train_data, train_options, train_method_name, ours_options, train_out);
  }
  if (*eval && !eval_model.empty())
    return run_evaluate_model(eval_data, eval_model, format, eval_out);
  if (*eval) {
    return run_evaluate(eval_data, eval_options, format, eval_out, save_model, model_method);
  }
  return 2;
}
