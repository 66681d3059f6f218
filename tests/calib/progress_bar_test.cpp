#include "calib/cli/progress_bar.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

namespace gyrogate::calib {
namespace {

TEST(ProgressBar, FormatsCellsAndPercentRoundedDown) {
  EXPECT_EQ(format_progress_bar(0.0, 10), "[----------]   0%");
  EXPECT_EQ(format_progress_bar(0.5, 10), "[#####-----]  50%");
  EXPECT_EQ(format_progress_bar(0.999, 10), "[#########-]  99%");
  EXPECT_EQ(format_progress_bar(1.0, 4), "[####] 100%");
}

TEST(ProgressBar, ClampsFractionsOutsideZeroToOneAndNaN) {
  EXPECT_EQ(format_progress_bar(-3.0, 4), "[----]   0%");
  EXPECT_EQ(format_progress_bar(7.0, 4), "[####] 100%");
  EXPECT_EQ(format_progress_bar(std::nan(""), 4), "[----]   0%");
  EXPECT_EQ(format_progress_bar(0.5, 0), "[-]  50%");  // at least one cell
}

TEST(ProgressBar, InALogPrintsOneLinePerLabelAndTheEnd) {
  std::ostringstream out;
  {
    ProgressBar bar(out, false, 4);
    bar.update(0.1, "x: a", "PSO 0/9");
    bar.update(0.2, "x: a", "PSO 1/9");
    bar.update(0.5, "x: b", "PSO 0/9");
    bar.update(1.0, "x: b", "PSO 9/9");
    bar.update(1.0, "x: b", "PSO 9/9");  // after completion: nothing
  }
  EXPECT_EQ(out.str(),
            "   [----]  10%  x: a\n"
            "   [##--]  50%  x: b\n"
            "   [####] 100%  x: b\n");
}

TEST(ProgressBar, OnATerminalRedrawsOneLineAndEndsIt) {
  std::ostringstream out;
  {
    ProgressBar bar(out, true, 4);
    bar.update(0.25, "long label", "PSO 1/3");
    bar.update(0.5, "short", "");
  }
  const std::string first = "   [#---]  25%  long label  PSO 1/3";
  const std::string second = "   [##--]  50%  short";
  EXPECT_EQ(out.str(),
            "\r" + first + "\r" + second + std::string(first.size() - second.size(), ' ') + "\n");
}

}  // namespace
}  // namespace gyrogate::calib
