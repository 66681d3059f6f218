// Reading other tools' gyro CSVs (fixtures written here, in the x-io Fusion and ROS
// `rostopic echo -p` layouts, from our own simulated numbers) and the checks before analysis.
#include "calib/recording/gyro_csv_import.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "calib/allan/allan_variance.hpp"
#include "calib/recording/recording_checks.hpp"
#include "calib/sim/normal_source.hpp"

namespace gyrogate::calib {
namespace {

using ::testing::HasSubstr;

// An x-io Fusion style CSV: ~100 Hz with jittering time stamps, rates in deg/s.
std::string FusionCsv(std::size_t rows, std::vector<double>* x_out = nullptr) {
  NormalSource n(11);
  std::string text =
      "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X "
      "(g),Accelerometer Y (g),Accelerometer Z (g)\n";
  char line[256];
  for (std::size_t i = 0; i < rows; ++i) {
    const double t = static_cast<double>(i) * 0.01 + 0.0002 * n.uniform();
    const double x = 0.3 + 0.05 * n.normal();
    if (x_out) x_out->push_back(x);
    std::snprintf(line, sizeof line, "%.6f,%.17g,%.6f,%.6f,0.01,-0.02,1.0\n", t, x,
                  -0.1 + 0.05 * n.normal(), 0.05 * n.normal());
    text += line;
  }
  return text;
}

// A ROS `rostopic echo -p /imu` CSV: time in ns, rates in rad/s.
std::string RosCsv(std::size_t rows) {
  NormalSource n(12);
  std::string text =
      "%time,field.header.seq,field.header.stamp,field.header.frame_id,field.orientation.x,"
      "field.orientation.y,field.orientation.z,field.orientation.w,field.angular_velocity.x,"
      "field.angular_velocity.y,field.angular_velocity.z,field.linear_acceleration.x,"
      "field.linear_acceleration.y,field.linear_acceleration.z\n";
  char line[512];
  for (std::size_t i = 0; i < rows; ++i) {
    const long long t_ns = 1700000000000000000LL + static_cast<long long>(i) * 5000000LL;
    std::snprintf(line, sizeof line, "%lld,%zu,%lld,imu_link,0,0,0,1,%.9f,%.9f,%.9f,0,0,9.81\n",
                  t_ns + 1000, i, t_ns, 0.001 * n.normal(), 0.001 * n.normal(),
                  0.01 + 0.001 * n.normal());
    text += line;
  }
  return text;
}

ImportOptions Mapped(const std::string& columns) {
  ImportOptions o;
  auto m = parse_column_mapping(columns);
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().message());
  if (m.ok()) o.columns = m.value();
  return o;
}

// An overlapping ADEV written out here, independent of calib/allan/allan_variance.cpp: cluster
// averages, their differences squared (Allan 1966, IEEE Std 952 eq. C.?).
double ReferenceAdev(const std::vector<double>& x, std::size_t m) {
  const std::size_t n = x.size();
  double sum = 0.0;
  std::size_t terms = 0;
  for (std::size_t k = 0; k + 2 * m <= n; ++k) {
    long double a = 0.0L, b = 0.0L;
    for (std::size_t i = 0; i < m; ++i) {
      a += x[k + i];
      b += x[k + m + i];
    }
    const double d = static_cast<double>((b - a) / static_cast<long double>(m));
    sum += d * d;
    ++terms;
  }
  return std::sqrt(sum / (2.0 * static_cast<double>(terms)));
}

TEST(GyroCsvImport, FusionLayoutThroughTheColumnMappingGivesTheReferenceAdev) {
  std::vector<double> x;
  const std::string text = FusionCsv(3000, &x);
  auto r = import_gyro_csv(text, "fusion.csv",
                           Mapped("time=Time (s),x=Gyroscope X (deg/s),z=Gyroscope Z (deg/s)"));
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_TRUE(r.value().has_axis[0]);
  EXPECT_FALSE(r.value().has_axis[1]);
  EXPECT_TRUE(r.value().has_axis[2]);
  EXPECT_TRUE(r.value().temp_degC.empty());
  ASSERT_EQ(r.value().size(), 3000u);
  auto timing = check_timing(r.value(), std::nullopt);
  ASSERT_TRUE(timing.ok());
  EXPECT_NEAR(timing.value().sample_rate_hz, 100.0, 2.0);
  EXPECT_GT(timing.value().jitter_rms_s, 0.0);
  EXPECT_TRUE(timing.value().gaps.empty());
  auto curve = compute_allan_deviation(r.value().rate_dps[0], 100.0);
  ASSERT_TRUE(curve.ok());
  ASSERT_EQ(curve.value().points.size(), 11u);  // m = 1 .. 1024
  for (const AllanPoint& p : curve.value().points) {
    EXPECT_NEAR(p.adev_dps / ReferenceAdev(x, p.cluster_size), 1.0, 1e-9) << p.cluster_size;
  }
}

TEST(GyroCsvImport, RosLayoutWithNanosecondsAndRadiansPerSecond) {
  ImportOptions o = Mapped(
      "time=%time,counter=field.header.seq,x=field.angular_velocity.x,"
      "y=field.angular_velocity.y,z=field.angular_velocity.z");
  o.time_unit = TimeUnit::kNanoseconds;
  o.rate_unit = RateUnit::kRadPerSecond;
  auto r = import_gyro_csv(RosCsv(400), "imu.csv", o);
  ASSERT_TRUE(r.ok()) << r.error().message();
  auto timing = check_timing(r.value(), std::nullopt);
  ASSERT_TRUE(timing.ok());
  EXPECT_NEAR(timing.value().sample_rate_hz, 200.0, 1e-3);
  EXPECT_TRUE(timing.value().gaps.empty());
  double mean_z = 0.0;
  for (double v : r.value().rate_dps[2]) mean_z += v / 400.0;
  EXPECT_NEAR(mean_z, 0.01 * 180.0 / std::numbers::pi, 0.01);
}

TEST(GyroCsvImport, TimeWindowIsSecondsFromTheFirstSample) {
  ImportOptions o = Mapped("time=Time (s),y=Gyroscope Y (deg/s)");
  o.from_s = 5.0;
  o.to_s = 10.0;
  auto r = import_gyro_csv(FusionCsv(3000), "fusion.csv", o);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_NEAR(r.value().time_s.front(), 5.0, 0.011);  // times count from the first row's
  EXPECT_NEAR(r.value().time_s.back(), 10.0, 0.011);
  EXPECT_NEAR(static_cast<double>(r.value().size()), 500.0, 2.0);
  o.from_s = 10.0;
  o.to_s = 5.0;
  EXPECT_THAT(import_gyro_csv(FusionCsv(100), "f.csv", o).error().message(),
              HasSubstr("--from/--to"));
}

// The simulator's own format through a window (evaluate --from/--to): the reference and floor
// columns are kept, cut to the same rows.
TEST(GyroCsvImport, OwnFormatWindowKeepsTheReferenceAndTheFloor) {
  std::string text(protocol::kRecordingHeaderXyzFloor);
  text += "\n";
  char line[256];
  for (int i = 0; i < 10; ++i) {
    std::snprintf(line, sizeof line, "%g,%d,%d,%d,25,%d,%d,%d,%g,%g,%g\n", 0.5 * i, i, 10 + i,
                  20 + i, 100 + i, 110 + i, 120 + i, 0.01 * i, 0.02 * i, 0.03 * i);
    text += line;
  }
  ImportOptions o;
  o.from_s = 1.0;
  o.to_s = 2.5;
  auto r = import_gyro_csv(text, "sim.csv", o);
  ASSERT_TRUE(r.ok()) << r.error().message();
  ASSERT_EQ(r.value().size(), 4u);  // t = 1, 1.5, 2, 2.5 s: rows 2 to 5
  EXPECT_EQ(r.value().ref_dps[2], (std::vector<double>{122, 123, 124, 125}));
  EXPECT_EQ(r.value().floor_dps[0], (std::vector<double>{0.02, 0.03, 0.04, 0.05}));
  auto rec = to_recording(r.value(), "evaluate");
  ASSERT_TRUE(rec.ok()) << rec.error().message();
  EXPECT_TRUE(rec.value().has_reference);
  ASSERT_TRUE(rec.value().has_floor);
  EXPECT_EQ(rec.value().raw_x_dps, (std::vector<double>{2, 3, 4, 5}));
  EXPECT_EQ(rec.value().floor_y_dps, (std::vector<double>{0.04, 0.06, 0.08, 0.1}));
  EXPECT_EQ(rec.value().floor_z_dps, (std::vector<double>{0.06, 0.09, 0.12, 0.15}));
  // A floor filled on some rows only is refused, as a reference is.
  const std::string ragged =
      std::string(protocol::kRecordingHeaderFloor) + "\n0,1,2,25,1,2,0.1,0.2\n1,1,2,25,1,2,,0.2\n";
  EXPECT_THAT(import_gyro_csv(ragged, "r.csv", ImportOptions{}).error().message(),
              HasSubstr("floor_x_dps is filled on some rows and empty on others"));
}

TEST(GyroCsvImport, BadInputNamesTheFileThePlaceAndTheRule) {
  const std::string good = "t,gx\n0,1\n0.01,2\n0.02,3\n";
  EXPECT_THAT(import_gyro_csv(good, "a.csv", Mapped("time=t,x=gyro")).error().message(),
              HasSubstr("a.csv:1: no column 'gyro' for x"));
  EXPECT_THAT(
      import_gyro_csv("t,gx\n0,1\n0.01,abc\n", "a.csv", Mapped("time=t,x=gx")).error().message(),
      HasSubstr("a.csv:3:2 (gx): not a finite number: 'abc'"));
  EXPECT_THAT(import_gyro_csv("t,gx\n0,1\n0,2\n", "a.csv", Mapped("time=t,x=gx")).error().message(),
              HasSubstr("a.csv:3:1 (t): time does not increase"));
  EXPECT_THAT(import_gyro_csv("t,gx\n0,1\n0.1\n", "a.csv", Mapped("time=t,x=#2")).error().message(),
              HasSubstr("a.csv:3: has 1 fields; column 2 is needed"));
  EXPECT_THAT(import_gyro_csv(good, "a.csv", Mapped("time=t,x=#7")).error().message(),
              HasSubstr("'#7' is not a column of a.csv"));
  EXPECT_THAT(parse_column_mapping("time=t,w=gx").error().message(), HasSubstr("unknown key 'w'"));
  EXPECT_THAT(parse_column_mapping("time=t").error().message(), HasSubstr("names no axis"));
  EXPECT_THAT(parse_rate_unit("deg/h").error().message(), HasSubstr("known: deg/s, rad/s"));
  EXPECT_THAT(parse_time_unit("min").error().message(), HasSubstr("known: s, ms, us, ns"));
  // The project's own header without --columns; a foreign one is told to use --columns.
  EXPECT_THAT(import_gyro_csv(good, "a.csv", {}).error().message(), HasSubstr("--columns"));
  auto own = import_gyro_csv("time_s,raw_x_dps,raw_y_dps,temp_degc\n0,1,2,25\n0.5,1,2,25\n",
                             "own.csv", {});
  ASSERT_TRUE(own.ok()) << own.error().message();
  EXPECT_EQ(own.value().temp_degC.size(), 2u);
  // Integer and decimal times mixed, not starting at 0: relative to the first row, in order.
  auto mixed = import_gyro_csv("t,g\n100,1\n100.5,2\n101,3\n", "m.csv", Mapped("time=t,x=g"));
  ASSERT_TRUE(mixed.ok()) << mixed.error().message();
  EXPECT_EQ(mixed.value().time_s, (std::vector<double>{0.0, 0.5, 1.0}));
}

TEST(RecordingChecks, AGapIsFoundWithItsTimeAndACounterJumpToo) {
  ImportedRecording r;
  r.source = "g.csv";
  for (int i = 0; i < 100; ++i) r.time_s.push_back(i < 50 ? i * 0.01 : 5.0 + i * 0.01);
  auto t = check_timing(r, std::nullopt);
  ASSERT_TRUE(t.ok());
  ASSERT_EQ(t.value().gaps.size(), 1u);
  EXPECT_EQ(t.value().gaps[0].row, 50u);
  EXPECT_NEAR(t.value().gaps[0].time_s, 5.5, 1e-9);
  EXPECT_NEAR(t.value().sample_rate_hz, 100.0, 1e-6);
  const RowRange keep = longest_gap_free_range(t.value(), r.size());
  EXPECT_EQ(keep.begin, 0u);
  EXPECT_EQ(keep.end, 50u);

  ImportedRecording c;
  for (int i = 0; i < 10; ++i) {
    c.time_s.push_back(i * 0.01);
    c.counter.push_back(i < 5 ? i : i + 3);
  }
  auto tc = check_timing(c, std::nullopt);
  ASSERT_TRUE(tc.ok());
  ASSERT_EQ(tc.value().gaps.size(), 1u);
  EXPECT_THAT(tc.value().gaps[0].rule, HasSubstr("frame counter 4 -> 8"));
  EXPECT_THAT(check_timing(c, 0.0).error().message(), HasSubstr("--rate-hz"));
}

TEST(RecordingChecks, StaticNoiseIsStaticAStepOrARampIsNot) {
  NormalSource n(3);
  std::vector<double> still(5000), step(5000), ramp(5000);
  for (std::size_t i = 0; i < still.size(); ++i) {
    still[i] = 0.2 + 0.05 * n.normal();
    step[i] = still[i] + (i > 2500 ? 1.0 : 0.0);
    ramp[i] = still[i] + 1e-4 * static_cast<double>(i);
  }
  EXPECT_FALSE(check_static(still).moving) << check_static(still).reason;
  EXPECT_TRUE(check_static(step).moving);
  EXPECT_THAT(check_static(ramp).reason, HasSubstr("trend"));
}

}  // namespace
}  // namespace gyrogate::calib
