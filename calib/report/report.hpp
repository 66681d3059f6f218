// The calibration report: one self-contained HTML page (no external file, no JavaScript) with
// the experiment's figures drawn by gnuplot (svg terminal) and inlined as <svg>, and its tables:
//  - Figure 5 (the paper's): per condition, axis x (and y on request), the turntable reference,
//    the raw gyro and every method's output over the test rows, roughest curve drawn first so
//    the smooth ones stay visible; for a condition whose reference moves, also a zoom of `zoom_s`
//    around its steepest change: the rates, and each method's error against the turntable (that
//    axis limited to twice the median over the curves of their 99th percentile of |error|, the
//    curves leaving it named in the caption);
//  - Figure 4: PSO convergence (best fitness per iteration) of the improved and of the standard
//    ELM, per axis, log y axis;
//  - Figure 6: per axis of `allan`, the Allan deviation before and after compensation, log-log,
//    with error bars and the fitted model curve (model_allan_variance) of each;
//  - the lead filter's Bode magnitude and step response per axis (section 6, when given);
//  - our Table 1 (format_results, Markdown rendered as HTML), the paper's Table 1, and the Allan
//    table (allan_table_markdown).
// Every string put in the page is HTML-escaped; strings put in gnuplot scripts are quoted so that
// gnuplot takes them literally (its svg terminal escapes them in turn).
//
// The building blocks have their own files: the gnuplot script (calib/report/gnuplot_script.hpp),
// gnuplot's run (gnuplot_process.hpp), the SVG made inline (svg_inline.hpp), HTML text and our
// Markdown (html_text.hpp), min/max decimation (decimation.hpp).
// gnuplot runs as a child process (no shell) with the script on its standard
// input and the SVG read from its standard output. The curves' points go to files in a private
// temporary directory (mkdtemp under TMPDIR or /tmp, "gyrocal-report-XXXXXX"), removed with its
// contents before render_report_html returns, whatever the outcome: gnuplot 5.4 reads data files
// about ten times as fast as inline data on its standard input. Thread-safety: the functions
// share no state; several reports may be rendered at once (each child's pipes are
// close-on-exec, so no other child inherits them).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "base/expected.hpp"
#include "calib/allan/allan_table.hpp"
#include "calib/evaluation/experiment.hpp"
#include "model/lead_filter.hpp"
#include "protocol/recording_csv.hpp"

namespace gyrogate::calib {

struct ReportInputs {
  std::string title;
  // Run with keep_series = true (render_report_html fails otherwise). Not owned.
  const ExperimentResult* experiment = nullptr;
  // The recordings of experiment->conditions, same order (time and reference columns are read
  // from them). Not owned.
  std::vector<const protocol::Recording*> recordings;
  // The first scored row of each condition (ConditionInput::test_begin), same order.
  std::vector<std::size_t> test_begin;
  // Per axis, may be empty (then Figure 6 and the Allan table are left out, with a note).
  std::vector<AllanComparison> allan;
  // Where the Allan curves come from, printed with Figure 6, e.g. "static recording, 600 s at
  // 2 kHz, compensated by the improved ELM".
  std::string allan_source;
  // Section 5, held-out dynamics (calib/evaluation/heldout_table.hpp: held_out_markdown()), and
  // where it comes from; empty: the section says none was run.
  std::string held_out_markdown;
  std::string held_out_source;
  // Section 6, the dynamics of a schema-2 model's lead filter (the held-out comparison's ours):
  // per axis with an identified sensor, a Bode magnitude plot (raw sensor, lead filter,
  // compensated) and the step response of raw and ours (model/training/lead_response.hpp).
  // Null: the section says none. Not owned.
  const model::LeadFilter* lead = nullptr;
  std::vector<std::string> lead_axis_names;  // names of the lead filter's axes
};

struct ReportOptions {
  // The gnuplot program: a path, or a name looked up in PATH. Run without arguments.
  std::string gnuplot = "gnuplot";
  // Figure 5: a series longer than this is reduced by min/max decimation (decimate_min_max);
  // at least 2.
  std::size_t max_points_per_series = 4000;
  // Figure 5 for every axis (y, and z when present) as well as x.
  bool time_series_both_axes = false;
  // Length of the zoom on a moving condition, in s; > 0.
  double zoom_s = 1.0;
  // A gnuplot run taking longer than this is killed and reported as an error; > 0.
  double gnuplot_timeout_s = 60.0;
};

// The page, UTF-8; for the paper's scenario at the default options about 2.5 MB. A condition
// with no test rows is listed and not drawn. Errors: a missing or inconsistent input (null
// experiment or recording, sizes that do not match experiment->conditions, a recording without
// reference or too short for its test rows, series not kept), a bad option, or a gnuplot run
// that fails; the latter's Error names the figure in `where` ("figure 'Figure 5: rate_0, axis
// x'") and the command, exit status and gnuplot's error output in `what`.
[[nodiscard]] Expected<std::string> render_report_html(const ReportInputs& inputs,
                                                       const ReportOptions& options = {});

}  // namespace gyrogate::calib
