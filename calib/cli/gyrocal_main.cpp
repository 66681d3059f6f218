// gyrocal: the calibration tool. Simulates gyros and turntables, trains compensation models from
// turntable recordings, compares them with the paper's baselines, analyses Allan variance.
//   gyrocal simulate | train | evaluate | allan | bias | plateaus | report | demo   (--help on
//   each)
// The command line's wiring only: CLI11 fills each command's options (calib/cli/*_command.hpp)
// and runs it; an error becomes "gyrocal: error: ..." on stderr and exit code 1.
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "calib/cli/allan_command.hpp"
#include "calib/cli/bias_command.hpp"
#include "calib/cli/data_options.hpp"
#include "calib/cli/demo.hpp"
#include "calib/cli/evaluate_command.hpp"
#include "calib/cli/plateaus_command.hpp"
#include "calib/cli/report_command.hpp"
#include "calib/cli/simulate_command.hpp"
#include "calib/cli/train_command.hpp"
#include "model/lead_filter.hpp"
#include "posix/raw_tty.hpp"
#include "protocol/frame_presets.hpp"

using namespace gyrogate;
using namespace gyrogate::calib;

namespace {

int fail(const Error& e) {
  std::fprintf(stderr, "gyrocal: error: %s\n", e.message().c_str());
  return 1;
}

int exit_code(const Status& status) { return status ? 0 : fail(status.error()); }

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

// Options shared by train, evaluate and report: which recordings, which rows train and test.
void add_data_options(CLI::App& app, DataOptions& o) {
  add_import_options(app, o.reading);
  app.add_option("--plan", o.plan,
                 "turntable plan (TOML: settle_s, [[segment]] start_s end_s x_dps y_dps z_dps) "
                 "cutting each --recording into its constant-rate segments")
      ->type_name("FILE");
  app.add_option("--recording,-r", o.recordings,
                 "turntable recording (CSV), PATH or PATH@RATE for a constant rate in deg/s");
  app.add_option("--holdout", o.holdouts, "test-only recording (e.g. a moving profile)");
  app.add_option("--calibration-run", o.calibration_runs,
                 "recording whose every row trains our variant only (a rate sweep)");
  app.add_option("--reference-rate", o.reference_rate_dps,
                 "constant turntable rate [deg/s] of recordings without reference columns");
  app.add_option("--reference", o.reference_axes,
                 "constant turntable rate per axis, x=RATE,y=RATE,z=RATE [deg/s], of "
                 "recordings without reference columns")
      ->type_name("RATES");
  app.add_option("--train-first", o.train_first,
                 "the first N samples of each recording train, the rest test (the paper: 100)");
  app.add_option("--train-range", o.train_range, "train on samples FIRST:END instead");
  app.add_option("--test-range", o.test_range, "score samples FIRST:END (default: the rest)");
}

// The methods' search settings (train, evaluate, report).
void add_training_options(CLI::App& app, TrainingOptions& o) {
  app.add_option("--seed", o.seed, "seed of the particle swarm and of the hidden layers");
  app.add_option("--iterations", o.iterations,
                 "PSO iterations (default: the paper's 100; ours v2 in train: 30)");
  app.add_option("--swarm", o.swarm, "PSO swarm size (the paper: 20)");
  app.add_option("--delay-taps", o.delay_taps, "delay-line length of our variant")
      ->check(CLI::Range(1, 64));
  app.add_option("--threads", o.threads, "PSO threads (0: all cores)");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gyrocal: simulate, train, evaluate and analyse MEMS gyro compensation models"};
  app.require_subcommand(1);

  auto* sim = app.add_subcommand(
      "simulate", "simulate a gyro on a turntable, write CSV and/or stream its frames");
  SimulateCommand simulate;
  SimulateRequest& sim_request = simulate.request;
  StreamRequest& stream = simulate.stream;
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
  sim->add_option("--out,-o", simulate.out,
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
  TrainCommand training;
  GyroModelTrainingOptions& ours_options = training.ours;
  add_data_options(*train, training.data);
  add_training_options(*train, training.training);
  train
      ->add_option("--method", training.method,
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
  train->add_option("--out,-o", training.out, "model file (JSON)")->required();

  auto* eval = app.add_subcommand("evaluate", "compare the methods on MAE/MSE (Table 1)");
  EvaluateCommand evaluation;
  add_data_options(*eval, evaluation.data);
  add_training_options(*eval, evaluation.training);
  eval->add_option("--format", evaluation.format, "markdown, csv or json");
  eval->add_option("--out,-o", evaluation.out, "write the table here instead of standard output");
  eval->add_option("--save-model", evaluation.save_model, "also write this method's model file");
  eval->add_option("--model-method", evaluation.model_method, "method of --save-model");
  eval->add_option("--model", evaluation.model,
                   "score this model file (schema 1 or 2) instead of training the methods; "
                   "counts and scores samples in and out of its trained envelope apart")
      ->type_name("FILE");

  auto* allan = app.add_subcommand(
      "allan", "Allan deviation curve with confidence intervals, Q, N, B, K, R (Table 3)");
  AllanCommand allan_command;
  allan->add_option("--recording,-r", allan_command.recording, "recording (CSV) of a static gyro")
      ->required();
  add_reading_options(*allan, allan_command.reading);
  allan->add_option("--model", allan_command.model,
                    "model file: also analyse the compensated rate");
  allan->add_option("--spacing", allan_command.spacing,
                    "cluster times: octave or log (10 per decade)");
  allan->add_option("--max-tau", allan_command.max_tau_s, "longest cluster time [s]");
  allan->add_option("--format", allan_command.format, "markdown, csv (the curve) or json");

  auto* bias = app.add_subcommand(
      "bias", "each axis' bias from a static recording, as TOML trim lines and Modbus values");
  BiasCommand bias_command;
  bias->add_option("--recording,-r", bias_command.recording, "recording (CSV) of a static gyro")
      ->required();
  add_reading_options(*bias, bias_command.reading);
  bias->add_option("--model", bias_command.model, "model file: the bias of the compensated rate");

  auto* plateaus = app.add_subcommand(
      "plateaus", "find the constant-rate plateaus of a turntable run; print them as a --plan");
  PlateausCommand plateaus_command;
  plateaus
      ->add_option("--recording,-r", plateaus_command.recording,
                   "recording (CSV) of a turntable run")
      ->required();
  add_import_options(*plateaus, plateaus_command.reading);
  plateaus->add_option("--rate-hz", plateaus_command.reading.rate_hz,
                       "sample rate [Hz] instead of 1 / the median time step");
  plateaus->add_option("--settle", plateaus_command.settle_s, "settle_s of the plan printed [s]")
      ->capture_default_str();
  plateaus->add_option("--min-duration", plateaus_command.min_duration_s, "shortest plateau [s]")
      ->capture_default_str();

  auto* report = app.add_subcommand("report", "evaluate and write a self-contained HTML report");
  ReportCommand report_command;
  add_data_options(*report, report_command.data);
  add_training_options(*report, report_command.training);
  report->add_option("--static", report_command.static_recording,
                     "static recording for the Allan figure");
  report->add_option("--model", report_command.model,
                     "schema-2 model whose lead filter's Bode plot and step response to draw");
  report->add_option("--out,-o", report_command.out, "HTML file");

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
  const CommandStreams io;
  if (*allan) return exit_code(run_allan(allan_command, io));
  if (*bias) return exit_code(run_bias(bias_command, io));
  if (*plateaus) return exit_code(run_plateaus(plateaus_command, io));
  if (*report) return exit_code(run_report(report_command, io));
  if (*demo) {
    demo_options.out_dir = demo_out;
    demo_options.interactive = posix::is_terminal(fileno(stdout));
    auto summary = run_demo(demo_options, std::cout);
    if (!summary) return fail(summary.error());
    return 0;
  }
  if (*sim) return exit_code(run_simulate(simulate, io));
  if (*train) return exit_code(run_train(training, io));
  if (*eval) return exit_code(run_evaluate(evaluation, io));
  return 2;
}
