#include "calib/cli/demo.hpp"

#include <chrono>
#include <cstdio>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "calib/allan/allan_table.hpp"
#include "calib/cli/progress_bar.hpp"
#include "calib/evaluation/experiment.hpp"
#include "calib/evaluation/heldout_comparison.hpp"
#include "calib/evaluation/results_table.hpp"
#include "calib/io/text_file.hpp"
#include "calib/recording/recording_file.hpp"
#include "calib/report/report.hpp"
#include "calib/sim/gyro_presets.hpp"
#include "calib/sim/simulator.hpp"

namespace gyrogate::calib {

namespace fs = std::filesystem;

namespace {

Error at_step(const char* step, const Error& e) { return Error{step, e.message()}; }

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Step 5: the paper's turntable runs with a three-axis gyro (the STIM300 preset), our variant
// trained on every axis (the constant rates' training rows and the sweep), its MAE beside the
// raw gyro's on the test rows at -20 deg/s (the live run's rate) and on the moving profile.
Expected<model::AxisModelFile> three_axis_model(const DemoOptions& o, std::ostream& out) {
  auto params = gyro_preset("stim300");
  if (!params) return at_step("three-axis gyro", params.error());
  auto scenario = paper_scenario(derive_seed(o.seed, 200), params.value());
  if (!scenario) return at_step("three-axis gyro", scenario.error());
  std::error_code ec;
  fs::create_directories(o.out_dir / "recordings" / "stim300", ec);
  if (ec) return Error{(o.out_dir / "recordings" / "stim300").string(), ec.message()};
  std::vector<ConditionInput> conditions;
  for (const ScenarioRecording& r : scenario.value()) {
    const fs::path path = o.out_dir / "recordings" / "stim300" / (r.name + ".csv");
    if (auto s = save_recording(path, r.recording); !s) return at_step("recordings", s.error());
    out << "   " << path.string() << ": " << r.recording.size() << " samples, "
        << r.recording.axis_count() << " axes\n";
    conditions.push_back(ConditionInput::first_rows(r.name, r.recording, r.training_samples));
  }
  ExperimentOptions eo;
  eo.seed = o.seed;
  eo.pso_iterations = o.pso_iterations;
  ProgressBar bar(out, o.interactive);
  const std::size_t axes = params.value().has_z ? 3 : 2;
  auto file = train_model_file(Method::kOurs, conditions, eo, {}, [&](std::size_t axis, int step) {
    bar.update(
        (static_cast<double>(axis) + static_cast<double>(step) / (o.pso_iterations + 1)) /
            static_cast<double>(axes),
        "axis " + std::string(axis_name(axis)) + ": " + std::string(to_string(Method::kOurs)),
        "PSO " + std::to_string(step - 1) + "/" + std::to_string(o.pso_iterations));
  });
  bar.finish();
  if (!file) return at_step("three-axis training", file.error());

  out << "\n| axis | condition | test samples | raw MAE [deg/s] | ours MAE [deg/s] |\n"
         "|---|---|---|---|---|\n";
  for (std::size_t axis = 0; axis < file.value().axes.size(); ++axis) {
    for (const ScenarioRecording& r : scenario.value()) {
      if (r.name != "rate_m20" && r.name != "moving") continue;
      const std::vector<double>& raw = r.recording.raw_dps(axis);
      const std::vector<double>& ref = r.recording.ref_dps(axis);
      const std::vector<double> ours =
          compensate_series(file.value().axes[axis], raw, r.recording.temp_degC);
      const std::size_t first = r.training_samples;
      const auto test = [first](const std::vector<double>& v) {
        return std::span<const double>(v).subspan(first);
      };
      char line[160];
      std::snprintf(line, sizeof line, "| %s | %s | %zu | %.3g | %.3g |\n",
                    std::string(axis_name(axis)).c_str(), r.name.c_str(), raw.size() - first,
                    score_series(test(raw), test(ref)).mae,
                    score_series(test(ours), test(ref)).mae);
      out << line;
    }
  }
  out << "\nMost of what is left is the STIM300's white noise (0.11 deg/s per sample at 2 kHz),\n"
         "which the delay line averages only in part.\n"
         "A model per axis sees that axis only: misalignment (another axis' rate) is learned only\n"
         "where the axes turn together, as on the constant-rate runs.\n\n";
  return file;
}

// Step 6 (issue 15): every method tuned on the lab's calibration run of the STIM300 preset,
// scored on the nineteen held-out recordings (another seed) against the floor, with the lag on the
// sines.
Expected<HeldOutComparison> held_out_step(const DemoOptions& o, const char* preset,
                                          std::ostream& out) {
  out << "   gyro preset '" << preset << "'\n";
  HeldOutComparisonOptions h;
  h.preset = preset;
  h.calibration_seed = derive_seed(o.seed, 300);
  h.heldout_seed = derive_seed(o.seed, 301);
  h.baselines.experiment.seed = o.seed;
  h.baselines.experiment.pso_iterations = o.pso_iterations;
  h.baselines.decimation = 100;
  h.ours.seed = o.seed;
  const auto t0 = std::chrono::steady_clock::now();
  auto c = run_held_out_comparison(h);
  if (!c) return at_step("held-out comparison", c.error());
  char took[96];
  std::snprintf(took, sizeof took, "in %.1f s", seconds_since(t0));
  out << "   calibration run (151.3 s at 2 kHz), every method tuned on it, nineteen held-out "
         "recordings, "
      << took << "\n"
      << held_out_comparison_markdown(c.value()) << '\n';
  return c;
}

}  // namespace

Expected<DemoSummary> run_demo(const DemoOptions& o, std::ostream& out) {
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  fs::create_directories(o.out_dir / "recordings", ec);
  if (ec) return Error{o.out_dir.string(), "cannot create the directory: " + ec.message()};

  out << "== 1. Simulating the paper's turntable runs (gyro preset 'paper', seed " << o.seed
      << ")\n";
  const std::vector<ScenarioRecording> scenario = paper_scenario(o.seed);
  std::vector<ConditionInput> conditions;
  for (const ScenarioRecording& r : scenario) {
    const fs::path path = o.out_dir / "recordings" / (r.name + ".csv");
    if (auto s = save_recording(path, r.recording); !s) return at_step("recordings", s.error());
    out << "   " << path.string() << ": " << r.recording.size() << " samples, "
        << r.training_samples << " for training"
        << (r.name == "sweep"         ? " (our variant only)"
            : r.training_samples == 0 ? " (test only)"
                                      : "")
        << '\n';
    ConditionInput c = ConditionInput::first_rows(r.name, r.recording, r.training_samples);
    if (r.name == "sweep") c.calibration_only = true;
    conditions.push_back(c);
  }

  out << "== 2. Training (PSO: swarm 20, " << o.pso_iterations
      << " iterations) and compensating every test recording\n";
  ExperimentOptions eo;
  eo.seed = o.seed;
  eo.pso_iterations = o.pso_iterations;
  eo.keep_series = o.report;
  ProgressBar bar(out, o.interactive);
  eo.progress = [&bar](const TrainingProgress& p) {
    bar.update(p.fraction(),
               "axis " + std::string(axis_name(static_cast<std::size_t>(p.axis))) + ": " +
                   std::string(to_string(p.method)),
               "PSO " + std::to_string(p.step - 1) + "/" + std::to_string(p.steps - 1));
  };
  auto result = run_experiment(conditions, eo);
  bar.finish();
  if (!result) return at_step("experiment", result.error());
  const ExperimentResult& r = result.value();

  out << "\n== 3. The paper's Table 1 and ours\n\n" << paper_table1_markdown() << '\n';
  out << format_results(r, TableFormat::kMarkdown);
  out << "A one-input static map scores far below the noise on constant-rate tests (it learns to\n"
         "output the three training rates) and fails on the moving profile; our variant, trained\n"
         "on a rate sweep too, keeps the noise but removes bias and scale error everywhere.\n\n";

  out << "== 4. Allan variance of a " << o.static_seconds
      << " s static run, before and after compensation\n\n";
  auto params = gyro_preset("paper");
  if (!params) return at_step("static run", params.error());
  const std::size_t n = static_cast<std::size_t>(o.static_seconds * kDefaultSampleRateHz);
  auto still = simulate(TurntableProfile::same(RateProfile::constant(0.0)), params.value(),
                        kDefaultSampleRateHz, n, derive_seed(o.seed, 100));
  if (!still) return at_step("static run", still.error());
  std::vector<AllanComparison> allan_paper, allan_ours;
  for (int axis = 0; axis < 2; ++axis) {
    const auto& raw = axis == 0 ? still.value().raw_x_dps : still.value().raw_y_dps;
    const model::AxisModelFile improved = model_file_of(r, Method::kImprovedElm);
    const model::AxisModelFile ours = model_file_of(r, Method::kOurs);
    const std::vector<double> a =
        compensate_series(improved.axes[axis], raw, still.value().temp_degC);
    const std::vector<double> b = compensate_series(ours.axes[axis], raw, still.value().temp_degC);
    auto ca = compare_allan(axis == 0 ? "x" : "y", raw, a, kDefaultSampleRateHz);
    if (!ca) return at_step("Allan (improved ELM)", ca.error());
    auto cb = compare_allan(axis == 0 ? "x" : "y", raw, b, kDefaultSampleRateHz);
    if (!cb) return at_step("Allan (ours)", cb.error());
    allan_paper.push_back(std::move(ca).value());
    allan_ours.push_back(std::move(cb).value());
  }
  out << "After = the improved ELM (the paper's model):\n\n"
      << allan_table_markdown(allan_paper) << "\nAfter = our variant:\n\n"
      << allan_table_markdown(allan_ours) << '\n';

  out << "== 5. A three-axis gyro, our variant per axis on the paper's runs (gyro preset "
         "'stim300', seed "
      << o.seed << ")\n";
  auto xyz = three_axis_model(o, out);
  if (!xyz) return xyz.error();

  out << "== 6. Held-out dynamics: every method tuned on a lab's calibration run, scored on "
         "recordings it has not seen\n";
  auto held = held_out_step(o, "stim300", out);
  if (!held) return held.error();
  auto held_mpu = held_out_step(o, "mpu6000", out);
  if (!held_mpu) return held_mpu.error();
  out << "MSE / floor: 1 is what the best memoryless calibration reaches (the floor is the\n"
         "sample's noise terms). Ours (v2, its STIM300 model runs the live gateway below) is the\n"
         "linear stage and residual networks where they help, behind a lead filter designed\n"
         "against the identified sensor (the 262 / 256 Hz low-pass, about 1.6 samples at 2 kHz)\n"
         "under contracts: never more gain than +0.5 dB, never more overshoot, never farther\n"
         "from the truth than raw at any frequency. Under those the lead filter is the identity:\n"
         "on motion ours keeps the sensor's lag (the causal floor, the best such filter fitted\n"
         "on each recording itself, is the identity too), and never amplifies vibration or\n"
         "rings on a shock. The filters (Kalman, wavelet) trade lag and smoothing for noise;\n"
         "the one-input ELMs cannot see the other axes' rates, so misalignment stays.\n\n";

  out << "== 7. Files\n";
  DemoSummary summary;
  summary.three_axis_model = o.out_dir / "model-stim300-ours.json";
  summary.live_model = o.out_dir / "model-stim300-ours-v2.json";
  summary.improved_model = o.out_dir / "model-improved-elm.json";
  summary.ours_model = o.out_dir / "model-ours.json";
  summary.results_markdown = o.out_dir / "results.md";
  const std::pair<fs::path, std::string> files[] = {
      {summary.improved_model, model::to_json(model_file_of(r, Method::kImprovedElm))},
      {summary.ours_model, model::to_json(model_file_of(r, Method::kOurs))},
      {summary.results_markdown, paper_table1_markdown() + "\n" +
                                     format_results(r, TableFormat::kMarkdown) + "\n" +
                                     allan_table_markdown(allan_paper)},
      {o.out_dir / "results.csv", format_results(r, TableFormat::kCsv)},
      {o.out_dir / "results.json", format_results(r, TableFormat::kJson)},
      {summary.three_axis_model, model::to_json(xyz.value())},
      {summary.live_model, model::to_json(held.value().ours_model)},
      {o.out_dir / "heldout-stim300.md", held_out_comparison_markdown(held.value())},
      {o.out_dir / "heldout-mpu6000.md", held_out_comparison_markdown(held_mpu.value())},
  };
  for (const auto& [path, text] : files) {
    if (auto s = save_text(path, text); !s) return at_step("files", s.error());
  }
  if (o.report) {
    ReportInputs in;
    in.title = "gyrogate calibration demo (simulated gyro, seed " + std::to_string(o.seed) + ")";
    in.experiment = &r;
    for (const ScenarioRecording& s : scenario) {
      if (s.name == "sweep") continue;
      in.recordings.push_back(&s.recording);
      in.test_begin.push_back(s.training_samples);
    }
    in.allan = allan_paper;
    in.held_out_markdown = held_out_comparison_markdown(held.value());
    in.lead = &held.value().ours_model.model.lead;
    in.lead_axis_names = held.value().ours_model.axis_names;
    in.held_out_source =
        "Gyro preset stim300: every method tuned on the lab's calibration run (seed " +
        std::to_string(derive_seed(o.seed, 300)) +
        "), scored on nineteen held-out recordings of another seed. MSE / floor: 1 is the best a "
        "memoryless calibration reaches; the lag is in sample periods at 2 kHz, on the sines.";
    in.allan_source = "static run, " + std::to_string(static_cast<int>(o.static_seconds)) +
                      " s at 2 kHz; after = the improved ELM (the paper's model)";
    auto html = render_report_html(in);
    if (!html) return at_step("report", html.error());
    summary.report_html = o.out_dir / "report.html";
    if (auto s = save_text(summary.report_html, html.value()); !s) {
      return at_step("report", s.error());
    }
  }
  out << "   model files: " << summary.improved_model.string() << " (the paper's model), "
      << summary.ours_model.string() << " (ours), " << summary.three_axis_model.string()
      << " (ours v1, x, y and z of the STIM300 preset), " << summary.live_model.string()
      << " (ours v2 of the STIM300 preset: the live gateway's)\n"
      << "   tables: " << summary.results_markdown.string() << " (also .csv, .json), "
      << (o.out_dir / "heldout-stim300.md").string()
      << " and heldout-mpu6000.md (held-out dynamics)\n";
  if (!summary.report_html.empty()) out << "   report: " << summary.report_html.string() << '\n';
  out << "   done in " << seconds_since(t0) << " s\n";
  return summary;
}

}  // namespace gyrogate::calib
