#include "calib/report/report.hpp"

#include <gmock/gmock.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <string>

#include <unistd.h>
#include <vector>

#include "calib/evaluation/experiment.hpp"
#include "calib/report/decimation.hpp"
#include "calib/report/gnuplot_process.hpp"
#include "calib/report/html_text.hpp"
#include "calib/sim/gyro_presets.hpp"
#include "calib/sim/simulator.hpp"

namespace gyrogate::calib {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t pos = text.find(what); pos != std::string::npos;
       pos = text.find(what, pos + what.size())) {
    ++n;
  }
  return n;
}

std::string sci3(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", v);
  return text;
}

// The part of the page from the figure whose <title> is `title` to its </figure>.
std::string figure_with_title(const std::string& html, const std::string& title) {
  const std::size_t t = html.find("<title>" + title);
  if (t == std::string::npos) return {};
  const std::size_t begin = html.rfind("<figure>", t);
  const std::size_t end = html.find("</figure>", t);
  return html.substr(begin, end - begin);
}

// The report's temporary directories present now.
std::set<std::string> temp_report_dirs() {
  std::set<std::string> dirs;
  for (const auto& e :
       std::filesystem::directory_iterator(std::filesystem::temp_directory_path())) {
    const std::string name = e.path().filename().string();
    if (name.starts_with("gyrocal-report-")) dirs.insert(name);
  }
  return dirs;
}

// A tiny version of the paper's experiment: two constant rates with 100 training rows each (the
// first with a name full of HTML specials) and a 3 s moving recording (a step at 2.5 s), test
// only; plus a 30 s static recording for the Allan figures.
class ReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const GyroErrorParams params = gyro_preset("paper").value();
    auto make = [&](const TurntableProfile& p, std::size_t n, std::uint64_t seed) {
      auto r = simulate(p, params, 2000.0, n, seed);
      EXPECT_TRUE(r.ok()) << r.error().message();
      return std::make_unique<protocol::Recording>(std::move(r).value());
    };
    s_ = new Shared;
    s_->rec.push_back(make(TurntableProfile::same(RateProfile::constant(0.0)), 100 + 2000, 1));
    s_->rec.push_back(make(TurntableProfile::same(RateProfile::constant(-20.0)), 100 + 1500, 2));
    s_->rec.push_back(make(paper_moving_profile(), 6000, 3));
    const std::vector<ConditionInput> conditions = {
        ConditionInput::first_rows("rate<0>&", *s_->rec[0], 100),
        ConditionInput::first_rows("rate_m20", *s_->rec[1], 100),
        {"moving", s_->rec[2].get(), 0, 0, 0, s_->rec[2]->size()},
    };
    ExperimentOptions options{.seed = 3,
                              .pso_iterations = 5,
                              .swarm_size = 6,
                              .ours_delay_taps = 4,
                              .threads = 1,
                              .keep_series = true,
                              .progress = {}};
    auto result = run_experiment(conditions, options);
    ASSERT_TRUE(result.ok()) << result.error().message();
    s_->result = std::move(result).value();

    auto still = make(TurntableProfile::same(RateProfile::constant(0.0)), 60000, 4);
    const model::AxisModelFile models = model_file_of(s_->result, Method::kImprovedElm);
    for (int axis = 0; axis < 2; ++axis) {
      const std::vector<double>& raw = axis == 0 ? still->raw_x_dps : still->raw_y_dps;
      const std::vector<double> compensated =
          compensate_series(models.axes[static_cast<std::size_t>(axis)], raw, still->temp_degC);
      auto c = compare_allan(axis == 0 ? "x" : "y", raw, compensated, 2000.0);
      ASSERT_TRUE(c.ok()) << c.error().message();
      s_->allan.push_back(std::move(c).value());
    }

    s_->inputs.title = "Calibration <test> & \"report\"";
    s_->inputs.experiment = &s_->result;
    for (const auto& r : s_->rec) s_->inputs.recordings.push_back(r.get());
    s_->inputs.test_begin = {100, 100, 0};
    s_->inputs.allan = s_->allan;
    s_->inputs.allan_source = "static recording <30 s> at 2 kHz, improved ELM";
    s_->inputs.held_out_markdown =
        "\nheldout-steps (floor MSE x 0.0125 (deg/s)^2)\n\n| method | x: MSE / floor |\n|---|---|\n"
        "| raw | 19.5 |\n| ours | 1.04 |\n";
    s_->inputs.held_out_source = "held-out <comparison>";
    ReportOptions report_options;
    report_options.max_points_per_series = 1000;
    // A temporary directory of this process's own: ctest runs other report tests at the same
    // time, whose directories must not be counted as ours.
    const std::filesystem::path tmp = std::filesystem::path(GYROGATE_BINARY_DIR) / "test-output" /
                                      ("report-tmp-" + std::to_string(::getpid()));
    std::filesystem::create_directories(tmp);
    ::setenv("TMPDIR", tmp.c_str(), 1);
    const auto before = temp_report_dirs();
    auto html = render_report_html(s_->inputs, report_options);
    s_->temp_dirs_left = temp_report_dirs().size() > before.size();
    ASSERT_TRUE(html.ok()) << html.error().message();
    s_->html = std::move(html).value();
  }
  static void TearDownTestSuite() {
    delete s_;
    s_ = nullptr;
  }
  void SetUp() override { ASSERT_FALSE(s_->html.empty()) << "the suite's setup failed"; }

  struct Shared {
    std::vector<std::unique_ptr<protocol::Recording>> rec;
    ExperimentResult result;
    std::vector<AllanComparison> allan;
    ReportInputs inputs;
    std::string html;
    bool temp_dirs_left = true;
  };
  static Shared* s_;
};
ReportTest::Shared* ReportTest::s_ = nullptr;

TEST_F(ReportTest, OneInlineSvgPerFigure) {
  const std::string& html = s_->html;
  // Figure 5: 3 conditions on axis x, plus rate and error zooms of the moving one;
  // Figure 4: 1; Figure 6: one per axis.
  EXPECT_EQ(count(html, "<svg"), 3u + 2u + 1u + 2u);
  EXPECT_EQ(count(html, "</svg>"), 8u);
  EXPECT_EQ(count(html, "<figure>"), 8u);
  EXPECT_EQ(count(html, "<figcaption>"), 8u);
  EXPECT_THAT(html, Not(HasSubstr("<?xml")));
  EXPECT_THAT(html, Not(HasSubstr("<script")));
  EXPECT_THAT(html, HasSubstr("<!DOCTYPE html>"));
  EXPECT_THAT(html, HasSubstr("</html>"));
}

TEST_F(ReportTest, TemporaryDataFilesAreRemovedAndNotNamed) {
  EXPECT_FALSE(s_->temp_dirs_left);
  EXPECT_THAT(s_->html, Not(HasSubstr("gyrocal-report-")));
  EXPECT_THAT(s_->html, Not(HasSubstr(".dat")));
}

TEST_F(ReportTest, IdsAreUniqueInThePage) {
  const std::string& html = s_->html;
  std::map<std::string, int> ids;
  for (const char* open : {"id='", "id=\""}) {
    for (std::size_t pos = html.find(open); pos != std::string::npos;
         pos = html.find(open, pos + 1)) {
      const std::size_t end = html.find(open[3], pos + 4);
      ++ids[html.substr(pos + 4, end - pos - 4)];
    }
  }
  ASSERT_GT(ids.size(), 8u);
  for (const auto& [id, n] : ids) EXPECT_EQ(n, 1) << id;
  // References follow their ids.
  EXPECT_THAT(html, HasSubstr("href='#f1_gpPt5'"));
  EXPECT_THAT(html, Not(HasSubstr("href='#gpPt5'")));
}

TEST_F(ReportTest, Figure5TitlesLabelsLegendAndDecimationNote) {
  const std::string f = figure_with_title(
      s_->html, "Figure 5 (ours): rate_m20, axis x, turntable, raw gyro and compensated rate");
  ASSERT_FALSE(f.empty());
  EXPECT_THAT(f, HasSubstr(">time [s]<"));
  EXPECT_THAT(f, HasSubstr(">rate [deg/s]<"));
  for (Method m : kAllMethods) EXPECT_THAT(f, HasSubstr(">" + std::string(to_string(m)) + "<"));
  EXPECT_THAT(f, HasSubstr(">turntable (reference)<"));
  // 1500 test samples drawn with at most 1000 points.
  EXPECT_THAT(f, HasSubstr("Min/max decimation: each series of 1500 samples is cut into 500"));

  const std::string moving = figure_with_title(
      s_->html, "Figure 5 (ours): moving, axis x, turntable, raw gyro and compensated rate");
  ASSERT_FALSE(moving.empty());
  EXPECT_THAT(moving, HasSubstr("6000 test samples"));
  EXPECT_THAT(moving, HasSubstr("the zooms below show it"));
}

TEST_F(ReportTest, ZoomOnTheMovingConditionAroundItsStep) {
  // The steepest change of the moving reference is its step at 2.5 s: the 1 s window is
  // its 2000 samples [2, 2.9995] s (the last 1 s of the recording).
  const std::string rate = figure_with_title(
      s_->html, "Figure 5 (ours), zoom: moving, axis x, 1 s around the steepest reference change");
  ASSERT_FALSE(rate.empty());
  EXPECT_THAT(rate, HasSubstr(">rate [deg/s]<"));
  EXPECT_THAT(rate, HasSubstr("2 s to 2.9995 s"));
  EXPECT_THAT(rate, HasSubstr("Min/max decimation: each series of 2000 samples is cut into 500"));
  const std::string error = figure_with_title(
      s_->html,
      "Figure 5 (ours), zoom: moving, axis x, error of each method against the turntable");
  ASSERT_FALSE(error.empty());
  EXPECT_THAT(error, HasSubstr(">error: output - turntable [deg/s]<"));
  EXPECT_THAT(error, HasSubstr(">time [s]<"));
  // Constant conditions get no zoom.
  EXPECT_THAT(s_->html, Not(HasSubstr("zoom: rate_m20")));
}

TEST_F(ReportTest, Figure4ConvergenceLogAxis) {
  const std::string f = figure_with_title(s_->html, "Figure 4 (ours): PSO convergence");
  ASSERT_FALSE(f.empty());
  EXPECT_THAT(f, HasSubstr(">PSO iteration (0: after initialisation)<"));
  EXPECT_THAT(f, HasSubstr(">best fitness: training-set MSE [(deg/s)^2]<"));
  EXPECT_THAT(f, HasSubstr(">improved ELM (paper), axis x<"));
  EXPECT_THAT(f, HasSubstr(">ELM (sigmoid), axis y<"));
  EXPECT_THAT(f, HasSubstr("log scale"));
  // Log tick labels ("1e-06") rather than linear ones.
  EXPECT_THAT(f, testing::ContainsRegex(">[ ]*[0-9]e-[0-9]+<"));
  EXPECT_THAT(f, HasSubstr(std::to_string(s_->result.axes[0].improved.search.convergence.size()) +
                           " entries"));
  EXPECT_EQ(s_->result.axes[0].improved.search.convergence.size(), 6u);  // 5 iterations + init
}

TEST_F(ReportTest, Figure6AllanLogLogWithModel) {
  for (const char* axis : {"x", "y"}) {
    const std::string f =
        figure_with_title(s_->html, std::string("Figure 6 (ours): Allan deviation, axis ") + axis);
    ASSERT_FALSE(f.empty()) << axis;
    EXPECT_THAT(f, HasSubstr(">cluster time tau [s]<"));
    EXPECT_THAT(f, HasSubstr(">Allan deviation sigma(tau) [deg/s]<"));
    EXPECT_THAT(f, HasSubstr(">before compensation (bars: 68 % chi-squared intervals)<"));
    EXPECT_THAT(f, HasSubstr(">after compensation: fitted model<"));
    EXPECT_THAT(f, testing::ContainsRegex(">[ ]*[0-9]e-[0-9]+<"));  // log y ticks
    EXPECT_THAT(f, HasSubstr("static recording &lt;30 s&gt; at 2 kHz"));
  }
}

TEST_F(ReportTest, TablesCarryOurAndThePapersValues) {
  const std::string& html = s_->html;
  const AxisResult& x = s_->result.axes[0];
  // Our Table 1: improved ELM (column 1) MAE and MSE of rate_m20 (condition 1), as format_results
  // prints them.
  EXPECT_THAT(html, HasSubstr("<td>" + sci3(x.stats[1][1].mae) + "</td>"));
  EXPECT_THAT(html, HasSubstr("<td>" + sci3(x.stats[1][1].mse) + "</td>"));
  EXPECT_THAT(html, HasSubstr("<th>improved ELM (paper)</th>"));
  // The paper's Table 1 (%.3g: 1.87e-3 -> 0.00187; 10.08 -> 10.1).
  EXPECT_THAT(html, HasSubstr("<td>0.00187</td>"));
  EXPECT_THAT(html, HasSubstr("<td>10.1</td>"));
  // The Allan tables.
  EXPECT_THAT(html, HasSubstr("<td>Q [arcsec]</td>"));
  EXPECT_THAT(html, HasSubstr("<td>K [deg/h/sqrt(h)]</td>"));
  EXPECT_THAT(html, HasSubstr("<th>Y after</th>"));
  EXPECT_THAT(html, HasSubstr("<td>8.35e-4</td>"));
  EXPECT_THAT(html,
              HasSubstr("<td>" +
                        format_allan_value(AllanTerm::kAngleRandomWalk,
                                           s_->allan[0].fit_before.coefficients.n_deg_per_sqrt_s) +
                        "</td>"));
  EXPECT_THAT(html, HasSubstr("<li>The paper prints Q in deg/h"));
  // Section 5, the held-out table as given, its source escaped.
  EXPECT_THAT(html, HasSubstr("<h2>5. Held-out dynamics: every method against the noise floor"));
  EXPECT_THAT(html, HasSubstr("<td>ours</td><td>1.04</td>"));
  EXPECT_THAT(html, HasSubstr("held-out &lt;comparison&gt;"));
}

TEST_F(ReportTest, EveryStringFromTheInputsIsEscaped) {
  const std::string& html = s_->html;
  EXPECT_THAT(html, Not(HasSubstr("rate<0")));
  EXPECT_THAT(html, Not(HasSubstr("<test>")));
  EXPECT_THAT(html, Not(HasSubstr("<30 s>")));
  EXPECT_THAT(html, HasSubstr("<title>Calibration &lt;test&gt; &amp; &quot;report&quot;</title>"));
  EXPECT_THAT(html, HasSubstr("<td>rate&lt;0&gt;&amp;</td>"));                // Table 1
  EXPECT_THAT(html, HasSubstr("<li>rate&lt;0&gt;&amp;: 2000 test samples"));  // summary
  EXPECT_THAT(html, HasSubstr("Condition rate&lt;0&gt;&amp;, axis x"));       // caption
  EXPECT_THAT(html, HasSubstr("rate&lt;0>&amp;, axis x, turntable"));         // gnuplot's SVG text
}

TEST(Report, ErrorsNameTheirCauseAndOptionsChangeTheFigures) {
  const GyroErrorParams params = gyro_preset("paper").value();
  auto rec = simulate(TurntableProfile::same(RateProfile::constant(-1.0)), params, 2000.0, 400, 9);
  ASSERT_TRUE(rec.ok());
  ExperimentOptions options{.seed = 1,
                            .pso_iterations = 2,
                            .swarm_size = 4,
                            .ours_delay_taps = 2,
                            .threads = 1,
                            .keep_series = true,
                            .progress = {}};
  auto result = run_experiment({ConditionInput::first_rows("rate_m1", rec.value(), 100)}, options);
  ASSERT_TRUE(result.ok()) << result.error().message();
  ReportInputs in;
  in.title = "t";
  in.experiment = &result.value();
  in.recordings = {&rec.value()};
  in.test_begin = {100};
  ReportOptions o;
  o.gnuplot = "/nonexistent/gnuplot";
  auto html = render_report_html(in, o);
  ASSERT_FALSE(html.ok());
  EXPECT_THAT(html.error().message(), HasSubstr("'/nonexistent/gnuplot'"));
  EXPECT_THAT(html.error().message(), HasSubstr("could not be started"));
  EXPECT_THAT(html.error().where, HasSubstr("Figure 5: rate_m1, axis x"));

  // Series not kept: named, before any gnuplot run.
  ExperimentResult no_series = result.value();
  for (AxisResult& a : no_series.axes) a.series.clear();
  in.experiment = &no_series;
  auto missing = render_report_html(in, o);
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(missing.error().message(), HasSubstr("keep_series = true"));

  // Both axes on request; no Allan input: no Figure 6, the paper's Table 3 still printed.
  in.experiment = &result.value();
  ReportOptions both;
  both.time_series_both_axes = true;
  auto two_axes = render_report_html(in, both);
  ASSERT_TRUE(two_axes.ok()) << two_axes.error().message();
  EXPECT_EQ(count(two_axes.value(), "<svg"), 3u);
  EXPECT_THAT(two_axes.value(), HasSubstr("<title>Figure 5 (ours): rate_m1, axis y,"));
  EXPECT_THAT(two_axes.value(), HasSubstr("No static recording was analysed"));
  EXPECT_THAT(two_axes.value(), HasSubstr("<td>8.35e-4</td>"));

  // A condition without test rows is listed but not drawn: the first figure is then Figure 4.
  ExperimentResult no_test_rows = result.value();
  no_test_rows.test_samples = {0};
  for (AxisResult& a : no_test_rows.axes) {
    for (auto& per_method : a.series) per_method[0].clear();
  }
  in.experiment = &no_test_rows;
  auto skipped = render_report_html(in, o);
  ASSERT_FALSE(skipped.ok());
  EXPECT_EQ(skipped.error().where, "figure 'Figure 4: PSO convergence'");

  // Inconsistent inputs.
  in.experiment = &result.value();
  in.test_begin = {100, 0};
  auto sizes = render_report_html(in);
  ASSERT_FALSE(sizes.ok());
  EXPECT_EQ(sizes.error().where, "test_begin");
  in.test_begin = {300};  // 300 + 300 test rows > 400
  auto beyond = render_report_html(in);
  ASSERT_FALSE(beyond.ok());
  EXPECT_THAT(beyond.error().message(), HasSubstr("do not fit"));
}

std::size_t open_fds() {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    ++n;
  }
  return n;
}

TEST(RunGnuplot, ClosesEveryDescriptorItOpened) {
  const std::size_t before = open_fds();
  auto ok = run_gnuplot_svg("gnuplot", "set terminal svg\nplot x\n", "ok");
  ASSERT_TRUE(ok.ok()) << ok.error().message();
  auto failed = run_gnuplot_svg("gnuplot", "set terminal svg\nplot nope(x)\n", "failed");
  ASSERT_FALSE(failed.ok());
  auto missing = run_gnuplot_svg("/nonexistent/gnuplot", "plot x\n", "missing");
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(
      missing.error().what,
      HasSubstr("gnuplot command '/nonexistent/gnuplot' could not be started: No such file"));
  EXPECT_EQ(open_fds(), before);
}

TEST(RunGnuplot, HungGnuplotIsKilledAfterTheTimeout) {
  const std::size_t before = open_fds();
  auto r = run_gnuplot_svg("gnuplot", "pause 600\n", "hung", 0.3);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().what, HasSubstr("did not finish within 0.3 s and was killed"));
  EXPECT_EQ(open_fds(), before);
}

TEST(RunGnuplot, FailingScriptQuotesGnuplotsError) {
  auto r = run_gnuplot_svg("gnuplot", "set terminal svg\nplot undefined_function_xyz(x)\n",
                           "test figure");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "figure 'test figure'");
  EXPECT_THAT(r.error().what, HasSubstr("gnuplot command 'gnuplot' exited with status 1"));
  EXPECT_THAT(r.error().what, HasSubstr("undefined function"));
}

TEST(RunGnuplot, NoSvgOnOutputIsAnError) {
  auto r = run_gnuplot_svg("gnuplot", "print 1\n", "quiet");
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error().what, HasSubstr("wrote no SVG"));
}

TEST(RunGnuplot, LargeScriptAndOutputDoNotDeadlock) {
  // About 400 kB of inline data in, a large SVG out: both pipes fill up several times over.
  std::string script = "set terminal svg size 400,300\n$d << EOD\n";
  for (int i = 0; i < 40000; ++i) script += std::to_string(i) + " " + std::to_string(i % 97) + "\n";
  script += "EOD\nplot $d using 1:2 with lines notitle\n";
  auto r = run_gnuplot_svg("gnuplot", script, "big");
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_GT(r.value().size(), 100000u);
  EXPECT_THAT(r.value(), HasSubstr("</svg>"));
}

TEST(DecimateMinMax, KeepsEachBucketsExtremesInTimeOrder) {
  const std::vector<double> v = {0, 5, 1, -3, 2, 2, 7, 0};
  EXPECT_EQ(decimate_min_max(v, 4), (std::vector<std::size_t>{1, 3, 6, 7}));
  EXPECT_EQ(decimate_min_max(v, 8), (std::vector<std::size_t>{0, 1, 2, 3, 4, 5, 6, 7}));
  // A constant bucket keeps one point; max_points < 2 counts as 2 (one bucket).
  const std::vector<double> flat(10, 1.0);
  EXPECT_EQ(decimate_min_max(flat, 4), (std::vector<std::size_t>{0, 5}));
  EXPECT_EQ(decimate_min_max(v, 0), (std::vector<std::size_t>{3, 6}));
  // The global extremes always survive.
  std::vector<double> spike(10000, 0.0);
  spike[4321] = 9.0;
  spike[777] = -9.0;
  const auto keep = decimate_min_max(spike, 100);
  EXPECT_LE(keep.size(), 100u);
  EXPECT_NE(std::find(keep.begin(), keep.end(), 4321u), keep.end());
  EXPECT_NE(std::find(keep.begin(), keep.end(), 777u), keep.end());
}

TEST(MarkdownToHtml, TablesListsParagraphsEscaped) {
  const std::string html =
      markdown_to_html("Caption <b>\n\n| a | b&c |\n|---|---|\n| 1 | <2> |\n\n- item 'x'\n- y\n");
  EXPECT_EQ(html,
            "<p>Caption &lt;b&gt;</p>\n"
            "<table>\n<thead><tr><th>a</th><th>b&amp;c</th></tr></thead>\n<tbody>\n"
            "<tr><td>1</td><td>&lt;2&gt;</td></tr>\n</tbody>\n</table>\n"
            "<ul>\n<li>item &#39;x&#39;</li>\n<li>y</li>\n</ul>\n");
}

TEST(HtmlEscape, AllFiveSpecials) {
  EXPECT_EQ(html_escape("<a href=\"x\">&'</a>"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;");
}

}  // namespace
}  // namespace gyrogate::calib
