// The gyrocal commands called as functions (calib/cli/*_command.hpp), without starting the binary:
// per command a bad input and the error naming it, and a run whose output and files are checked.
// (tests/calib/gyrocal_cli_test.cpp runs the real binary.)
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "calib/cli/allan_command.hpp"
#include "calib/cli/bias_command.hpp"
#include "calib/cli/evaluate_command.hpp"
#include "calib/cli/model_option.hpp"
#include "calib/cli/plateaus_command.hpp"
#include "calib/cli/report_command.hpp"
#include "calib/cli/simulate_command.hpp"
#include "calib/cli/train_command.hpp"
#include "calib/recording/recording_file.hpp"

namespace {

namespace fs = std::filesystem;
using namespace gyrogate;
using namespace gyrogate::calib;

// A FILE* that writes into memory (open_memstream), as a command's `out` or `err`.
class MemoryStream {
 public:
  MemoryStream() : file_(open_memstream(&buffer_, &size_)) {}
  ~MemoryStream() {
    std::fclose(file_);
    std::free(buffer_);
  }
  MemoryStream(const MemoryStream&) = delete;
  MemoryStream& operator=(const MemoryStream&) = delete;

  [[nodiscard]] std::FILE* file() const { return file_; }
  [[nodiscard]] std::string text() const {
    std::fflush(file_);
    return std::string(buffer_, size_);
  }

 private:
  char* buffer_ = nullptr;
  std::size_t size_ = 0;
  std::FILE* file_;
};

class GyrocalCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(GYROGATE_BINARY_DIR) / "test-output" / "gyrocal-commands" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }

  [[nodiscard]] CommandStreams streams() const { return {out_.file(), err_.file()}; }

  // A simulated recording written by the simulate command; returns its path.
  std::string simulated(const std::string& name, const std::string& scenario, double rate_dps,
                        std::size_t samples) {
    SimulateCommand c;
    c.request.scenario = scenario;
    c.request.rate_dps = rate_dps;
    c.request.samples = samples;
    c.request.seed = 3;
    c.out = (dir_ / (name + ".csv")).string();
    MemoryStream out, err;
    const Status s = run_simulate(c, {out.file(), err.file()});
    EXPECT_TRUE(s) << (s ? "" : s.error().message());
    return c.out;
  }

  // A schema-1 model (the standard ELM, a short search) trained on two constant rates.
  std::string trained_elm(TrainCommand* command = nullptr) {
    TrainCommand c;
    c.data.recordings = {simulated("rate_0", "constant", 0.0, 300),
                         simulated("rate_m20", "constant", -20.0, 300)};
    c.training.iterations = 2;
    c.training.swarm = 4;
    c.training.threads = 1;
    c.method = "elm";
    c.out = (dir_ / "elm.json").string();
    MemoryStream out, err;
    const Status s = run_train(c, {out.file(), err.file()});
    EXPECT_TRUE(s) << (s ? "" : s.error().message());
    if (command != nullptr) *command = c;
    return c.out;
  }

  fs::path dir_;
  MemoryStream out_, err_;
};

TEST_F(GyrocalCommand, SimulateWritesTheRecordingItNames) {
  SimulateCommand c;
  c.request.scenario = "constant";
  c.request.rate_dps = -20.0;
  c.request.samples = 200;
  c.out = (dir_ / "constant.csv").string();
  const Status s = run_simulate(c, streams());
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ(out_.text(),
            c.out + ": 200 samples at 2000 Hz, scenario constant, gyro preset paper\n");
  auto recording = load_recording(RecordingSpec{c.out, std::nullopt});
  ASSERT_TRUE(recording) << recording.error().message();
  ASSERT_EQ(recording.value().size(), 200u);
  EXPECT_DOUBLE_EQ(recording.value().ref_x_dps.front(), -20.0);
}

TEST_F(GyrocalCommand, SimulateWithoutOutputSaysOutIsRequired) {
  SimulateCommand c;
  c.request.scenario = "constant";
  const Status s = run_simulate(c, streams());
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().where, "--out");
  EXPECT_EQ(s.error().what.rfind("is required: a directory", 0), 0u) << s.error().what;
}

TEST_F(GyrocalCommand, TrainWritesASchemaOneModelFile) {
  TrainCommand c;
  const std::string path = trained_elm(&c);
  auto model = load_model_file(path);
  ASSERT_TRUE(model) << model.error().message();
  EXPECT_EQ(model.value().schema_version(), 1);
  // And it says so on `out`.
  const Status s = run_train(c, streams());
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_NE(out_.text().find("model file: " + path + "\n"), std::string::npos) << out_.text();
}

TEST_F(GyrocalCommand, TrainNamesAnUnknownMethod) {
  TrainCommand c;
  c.method = "magic";
  c.out = (dir_ / "never.json").string();
  const Status s = run_train(c, streams());
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().where, "--method");
  EXPECT_EQ(s.error().what, "unknown method 'magic' (known: ours, ours_v1, improved_elm, elm)");
  EXPECT_FALSE(fs::exists(c.out));
}

TEST_F(GyrocalCommand, EvaluateScoresAModelFileOnEveryRecording) {
  TrainCommand trained;
  EvaluateCommand c;
  c.model = trained_elm(&trained);
  c.data = trained.data;
  const Status s = run_evaluate(c, streams());
  ASSERT_TRUE(s) << s.error().message();
  const std::string table = out_.text();
  EXPECT_EQ(table.rfind("| recording | axis | samples | model MSE |", 0), 0u) << table;
  EXPECT_NE(table.find("| rate_0 | x | 200 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| rate_m20 | y | 200 |"), std::string::npos) << table;
}

TEST_F(GyrocalCommand, EvaluateNamesAnUnknownFormat) {
  EvaluateCommand c;
  c.format = "xml";
  const Status s = run_evaluate(c, streams());
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().where, "--format");
  EXPECT_EQ(s.error().what, "unknown format 'xml' (known: markdown, csv, json)");
}

TEST_F(GyrocalCommand, AllanAnalysesEveryAxisOfAStaticRecording) {
  AllanCommand c;
  c.recording = simulated("still", "static", 0.0, 20000);
  const Status s = run_allan(c, streams());
  ASSERT_TRUE(s) << s.error().message();
  const std::string text = out_.text();
  EXPECT_EQ(text.rfind("# Allan deviation of " + c.recording + "\n", 0), 0u) << text;
  EXPECT_NE(text.find("## Axis x (raw)"), std::string::npos) << text;
  EXPECT_NE(text.find("## Axis y (raw)"), std::string::npos) << text;
  EXPECT_NE(err_.text().find("no --model: only the raw rates are analysed"), std::string::npos);
}

TEST_F(GyrocalCommand, AllanNamesAnUnknownSpacing) {
  AllanCommand c;
  c.recording = (dir_ / "never_read.csv").string();
  c.spacing = "linear";
  const Status s = run_allan(c, streams());
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().where, "--spacing");
  EXPECT_EQ(s.error().what, "unknown spacing 'linear' (known: octave, log)");
}

TEST_F(GyrocalCommand, BiasPrintsTheTrimOfEveryAxis) {
  BiasCommand c;
  c.recording = simulated("still", "static", 0.0, 20000);
  const Status s = run_bias(c, streams());
  ASSERT_TRUE(s) << s.error().message();
  const std::string text = out_.text();
  EXPECT_NE(text.find("[model]\nbias_trim_x_dps = "), std::string::npos) << text;
  EXPECT_NE(text.find("\nbias_trim_y_dps = "), std::string::npos) << text;
  EXPECT_NE(text.find("#   holding 10 (bias_trim_x_dps) = "), std::string::npos) << text;
}

TEST_F(GyrocalCommand, BiasNamesAModelFileItCannotRead) {
  BiasCommand c;
  c.recording = (dir_ / "never_read.csv").string();
  c.model = (dir_ / "missing.json").string();
  const Status s = run_bias(c, streams());
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().where, c.model);
  EXPECT_EQ(s.error().what, "cannot be opened for reading");
}

TEST_F(GyrocalCommand, PlateausPrintsAPlanOfTheRun) {
  PlateausCommand c;
  c.recording = simulated("still", "static", 0.0, 10000);  // 5 s at 2 kHz
  const Status s = run_plateaus(c, streams());
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_NE(out_.text().find("[[segment]]"), std::string::npos) << out_.text();
  EXPECT_NE(err_.text().find("gyrocal: plateau "), std::string::npos) << err_.text();
}

TEST_F(GyrocalCommand, PlateausSaysWhenThereIsNone) {
  PlateausCommand c;
  c.recording = simulated("still", "static", 0.0, 10000);
  c.min_duration_s = 100.0;
  const Status s = run_plateaus(c, streams());
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().where, c.recording);
  EXPECT_EQ(s.error().what, "has no plateau of 100 s or longer");
}

TEST_F(GyrocalCommand, ReportRefusesASchemaOneModel) {
  ReportCommand c;
  c.model = trained_elm();
  c.out = (dir_ / "report.html").string();
  const Status s = run_report(c, streams());
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().where, "--model");
  EXPECT_EQ(s.error().what, c.model +
                                " is a schema-1 model (one per axis, no lead filter): the "
                                "report's dynamics need schema 2");
  EXPECT_FALSE(fs::exists(c.out));
}

TEST_F(GyrocalCommand, ReportWritesTheHtmlFile) {
  ReportCommand c;
  c.data.recordings = {simulated("rate_0", "constant", 0.0, 300),
                       simulated("rate_m20", "constant", -20.0, 300)};
  c.training.iterations = 2;
  c.training.swarm = 4;
  c.training.threads = 1;
  c.out = (dir_ / "report.html").string();
  const Status s = run_report(c, streams());
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_EQ(out_.text(), "report: " + c.out + "\n");
  std::ifstream in(c.out);
  std::stringstream html;
  html << in.rdbuf();
  EXPECT_EQ(html.str().rfind("<!DOCTYPE html>", 0), 0u) << html.str().substr(0, 200);
  EXPECT_NE(html.str().find("rate_m20"), std::string::npos);
}

}  // namespace
