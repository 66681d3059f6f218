#include "calib/allan/allan_table.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gyrogate::calib {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

// Coefficients chosen so that every datasheet figure is exact in %.3e:
//   N 1e-3 deg/sqrt(s) = 6.000e-02 deg/sqrt(h), B 1e-4 deg/s = 3.600e-01 deg/h, ...
AllanComparison hand_made(std::string axis, double scale) {
  AllanComparison c;
  c.axis = std::move(axis);
  AllanCoefficients before;
  before.q_deg = 1e-6 * scale;             // 3.600e-03 arcsec at scale 1
  before.n_deg_per_sqrt_s = 1e-3 * scale;  // 6.000e-02 deg/sqrt(h)
  before.b_dps = 1e-4 * scale;             // 3.600e-01 deg/h
  before.k_dps_per_sqrt_s = 0.0;           // at bound
  before.r_dps_per_s = 1e-8 * scale;       // 1.296e-01 deg/h^2
  c.fit_before.coefficients = before;
  c.fit_before.at_zero[static_cast<std::size_t>(AllanTerm::kRateRandomWalk)] = true;
  AllanCoefficients after = before;
  after.n_deg_per_sqrt_s = before.n_deg_per_sqrt_s / 4.0;  // ratio 4
  after.b_dps = before.b_dps / 2.0;                        // ratio 2
  c.fit_after.coefficients = after;
  c.fit_after.at_zero = c.fit_before.at_zero;
  c.slope_before.n_deg_per_sqrt_s = 2e-3 * scale;  // 1.200e-01 deg/sqrt(h)
  c.slope_after.n_deg_per_sqrt_s = 5e-4 * scale;   // 3.000e-02 deg/sqrt(h)
  c.slope_after.b_dps = 1e-5 * scale;              // 3.600e-02 deg/h
  return c;
}

std::string line_starting(const std::string& text, const std::string& prefix, int occurrence) {
  std::size_t pos = 0;
  for (int seen = 0;; ++seen) {
    pos = text.find("\n" + prefix, pos);
    if (pos == std::string::npos) return {};
    if (seen == occurrence) break;
    pos += 1;
  }
  const std::size_t end = text.find('\n', pos + 1);
  return text.substr(pos + 1, end - pos - 1);
}

TEST(AllanRowLabel, DatasheetUnitsOfTheAllanCode) {
  EXPECT_EQ(allan_row_label(AllanTerm::kQuantization), "Q [arcsec]");
  EXPECT_EQ(allan_row_label(AllanTerm::kAngleRandomWalk), "N [deg/sqrt(h)]");
  EXPECT_EQ(allan_row_label(AllanTerm::kBiasInstability), "B [deg/h]");
  EXPECT_EQ(allan_row_label(AllanTerm::kRateRandomWalk), "K [deg/h/sqrt(h)]");
  EXPECT_EQ(allan_row_label(AllanTerm::kRateRamp), "R [deg/h^2]");
  EXPECT_EQ(format_allan_value(AllanTerm::kAngleRandomWalk, 1e-3), "6.000e-02");
  EXPECT_EQ(format_allan_value(AllanTerm::kRateRamp, 1e-8), "1.296e-01");
}

TEST(AllanTableMarkdown, FitRowsWithUnitsAndBoundCells) {
  const std::string md = allan_table_markdown({hand_made("x", 1.0), hand_made("y", 2.0)});
  // The header of our two tables.
  EXPECT_EQ(line_starting(md, "| term | X", 0),
            "| term | X before | X after | Y before | Y after |");
  EXPECT_EQ(line_starting(md, "| Q [arcsec]", 0),
            "| Q [arcsec] | 3.600e-03 | 3.600e-03 | 7.200e-03 | 7.200e-03 |");
  EXPECT_EQ(line_starting(md, "| N [deg/sqrt(h)]", 0),
            "| N [deg/sqrt(h)] | 6.000e-02 | 1.500e-02 | 1.200e-01 | 3.000e-02 |");
  EXPECT_EQ(line_starting(md, "| B [deg/h]", 0),
            "| B [deg/h] | 3.600e-01 | 1.800e-01 | 7.200e-01 | 3.600e-01 |");
  EXPECT_EQ(line_starting(md, "| K [deg/h/sqrt(h)]", 0),
            "| K [deg/h/sqrt(h)] | 0 (at bound) | 0 (at bound) | 0 (at bound) | 0 (at bound) |");
  EXPECT_EQ(line_starting(md, "| R [deg/h^2]", 0),
            "| R [deg/h^2] | 1.296e-01 | 1.296e-01 | 2.592e-01 | 2.592e-01 |");
}

TEST(AllanTableMarkdown, SlopeMethodNotFoundCells) {
  const std::string md = allan_table_markdown({hand_made("x", 1.0), hand_made("y", 2.0)});
  // Second occurrence of each row label: the slope-method table.
  EXPECT_EQ(line_starting(md, "| Q [arcsec]", 1),
            "| Q [arcsec] | not found | not found | not found | not found |");
  EXPECT_EQ(line_starting(md, "| N [deg/sqrt(h)]", 1),
            "| N [deg/sqrt(h)] | 1.200e-01 | 3.000e-02 | 2.400e-01 | 6.000e-02 |");
  EXPECT_EQ(line_starting(md, "| B [deg/h]", 1),
            "| B [deg/h] | not found | 3.600e-02 | not found | 7.200e-02 |");
  EXPECT_THAT(md, HasSubstr("slope method"));
}

TEST(AllanTableMarkdown, PaperTable3AsPrintedWithNote) {
  const std::string md = allan_table_markdown({hand_made("x", 1.0)});
  EXPECT_THAT(md, HasSubstr("| Q [deg/h] | 8.35e-4 | 7.22e-6 | 5.25e-4 | 9.81e-6 |"));
  EXPECT_THAT(md, HasSubstr("| N [deg/h^0.5] | 1.19e-4 | 9.28e-7 | 2.88e-4 | 4.66e-6 |"));
  EXPECT_THAT(md, HasSubstr("| B [deg/h] | 9.91e-3 | 9.97e-5 | 2.17e-2 | 8.83e-4 |"));
  EXPECT_THAT(md, HasSubstr("| K [deg/h^1.5] | 1.65e-1 | 1.57e-3 | 3.61e-4 | 1.41e-4 |"));
  EXPECT_THAT(md, HasSubstr("| R [deg/h^2] | 8.60e-1 | 8.12e-3 | 1.88 | 7.28e-2 |"));
  EXPECT_THAT(md, HasSubstr("not a unit of angle"));
  EXPECT_THAT(md, HasSubstr("closed-loop"));
}

TEST(AllanTableMarkdown, ImprovementRatiosOursAndPaper) {
  const std::string md = allan_table_markdown({hand_made("x", 1.0), hand_made("z", 1.0)});
  EXPECT_THAT(md, HasSubstr("| term | X ours | X paper | Z ours | Z paper |"));
  // N: ours 4, paper 1.19e-4 / 9.28e-7 = 128.2...; axis z has no paper column.
  EXPECT_THAT(md, HasSubstr("| N | 4 | 128 | 4 | - |"));
  EXPECT_THAT(md, HasSubstr("| B | 2 | 99.4 | 2 | - |"));
  // K is at its bound on both sides: no ratio.
  EXPECT_THAT(md, HasSubstr("| K | - | 105 | - | - |"));
}

TEST(AllanTableMarkdown, NoAxesGivesOnlyThePaperTable) {
  const std::string md = allan_table_markdown({});
  EXPECT_THAT(md, HasSubstr("| Q [deg/h] | 8.35e-4"));
  EXPECT_THAT(
      md, Not(HasSubstr(
              "X before | X after | Y before | Y after |\n|---|---|---|---|---|\n| Q [arcsec]")));
  EXPECT_THAT(md, Not(HasSubstr("[arcsec] |")));
}

TEST(PaperTable3, FiguresMatchTheirPrintedText) {
  ASSERT_EQ(paper_table3().size(), kAllanTermCount);
  for (const PaperTable3Row& row : paper_table3()) {
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_DOUBLE_EQ(row.value[i], std::stod(std::string(row.printed[i])));
    }
  }
  EXPECT_EQ(paper_table3()[0].unit, "deg/h");
  EXPECT_EQ(paper_table3()[4].printed[2], "1.88");
}

TEST(AllanTableJson, DatasheetUnitsNullsAndPaper) {
  const auto j = nlohmann::json::parse(allan_table_json({hand_made("x", 1.0)}));
  EXPECT_EQ(j["units"]["N"], "deg/sqrt(h)");
  EXPECT_NEAR(j["axes"]["x"]["before"]["fit"]["N"].get<double>(), 0.06, 1e-15);
  EXPECT_NEAR(j["axes"]["x"]["after"]["fit"]["B"].get<double>(), 0.18, 1e-15);
  EXPECT_TRUE(j["axes"]["x"]["before"]["slope"]["Q"].is_null());
  EXPECT_NEAR(j["axes"]["x"]["after"]["slope"]["B"].get<double>(), 0.036, 1e-15);
  EXPECT_EQ(j["axes"]["x"]["before"]["fit_at_zero"], nlohmann::json::array({"K"}));
  EXPECT_EQ(j["paper_table3"]["units_as_printed"]["K"], "deg/h^1.5");
  EXPECT_DOUBLE_EQ(j["paper_table3"]["values"]["y_after"]["R"].get<double>(), 7.28e-2);
}

TEST(CompareAllan, WhiteNoiseBeforeAndScaledAfter) {
  // White rate noise of density 1e-3 deg/sqrt(s) at 1 kHz; "compensated" = the same noise / 4.
  constexpr double fs = 1000.0;
  constexpr double n = 1e-3;
  std::mt19937_64 engine(7);
  std::normal_distribution<double> normal(0.0, n * std::sqrt(fs));
  std::vector<double> raw(200000), compensated(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) {
    raw[i] = 0.01 + normal(engine);
    compensated[i] = raw[i] / 4.0;
  }
  AllanFitOptions fit;
  fit.fit_term = {false, true, false, false, false};  // N only
  auto c = compare_allan("x", raw, compensated, fs, {}, fit);
  ASSERT_TRUE(c.ok()) << c.error().message();
  EXPECT_EQ(c.value().axis, "x");
  EXPECT_EQ(c.value().before.sample_count, raw.size());
  EXPECT_NEAR(c.value().fit_before.coefficients.n_deg_per_sqrt_s, n, 0.05 * n);
  EXPECT_NEAR(c.value().fit_after.coefficients.n_deg_per_sqrt_s, n / 4.0, 0.05 * n / 4.0);
  ASSERT_TRUE(c.value().slope_before.n_deg_per_sqrt_s.has_value());
  EXPECT_NEAR(*c.value().slope_before.n_deg_per_sqrt_s, n, 0.1 * n);
  const std::string md = allan_table_markdown({c.value()});
  EXPECT_THAT(md, HasSubstr("| N | 4 |"));  // the ratio of exactly scaled noise
}

TEST(CompareAllan, ErrorsNameTheSide) {
  const std::vector<double> raw(100, 0.0), shorter(99, 0.0);
  auto mismatch = compare_allan("x", raw, shorter, 100.0);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_THAT(mismatch.error().message(), HasSubstr("99"));
  const std::vector<double> one(1, 0.0);
  auto too_short = compare_allan("x", one, one, 100.0);
  ASSERT_FALSE(too_short.ok());
  EXPECT_THAT(too_short.error().message(), HasSubstr("before"));
}

}  // namespace
}  // namespace gyrogate::calib
