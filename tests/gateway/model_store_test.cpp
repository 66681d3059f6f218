#include "gateway/model_store.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include <gtest/gtest.h>

#include "config/settings.hpp"
#include "gateway/model_loading.hpp"
#include "model/elm.hpp"
#include "model/training/elm_training.hpp"
#include "tests/gateway/test_model.hpp"

namespace gyrogate::gateway {
namespace {

namespace fs = std::filesystem;

std::string model_json(double scale_error) {
  model::training::Dataset d;
  d.inputs.resize(30, 1);
  d.targets.resize(30);
  for (int i = 0; i < 30; ++i) {
    d.targets(i) = -20.0 + i;
    d.inputs(i, 0) = (1.0 + scale_error) * d.targets(i);
  }
  model::training::ElmSpec spec;
  spec.hidden_neurons = 3;
  model::AxisModel x{"x", model::training::train_elm(d, model::InputLayout{}, spec).value(), {}};
  x.training.method = "test";
  return model::to_json(model::AxisModelFile{{x, model::AxisModel{"y", std::nullopt, {}}}});
}

class ModelStoreTest : public ::testing::Test {
 protected:
  // A directory of this test's own: ctest runs each test as a process of its own, the two of
  // this suite at the same time under -j, and one writing the other's file breaks both.
  void SetUp() override {
    path_ = fs::path(GYROGATE_BINARY_DIR) / "test-output" / "model_store" /
            (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "-" +
             std::to_string(::getpid())) /
            "model.json";
    fs::create_directories(path_.parent_path());
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(path_.parent_path(), ec);
  }
  void write(const std::string& text) { std::ofstream(path_, std::ios::trunc) << text; }
  fs::path path_;
};

TEST_F(ModelStoreTest, BypassUntilAModelIsLoaded) {
  ModelStore store;
  EXPECT_FALSE(store.loaded());
  EXPECT_TRUE(store.compensator("x").is_bypass());
  write(model_json(0.02));
  ASSERT_TRUE(store.load(path_).ok());
  EXPECT_TRUE(store.loaded());
  EXPECT_EQ(store.generation(), 1u);
  EXPECT_EQ(store.identity(), "model.json (test)");
  model::AxisCompensator x = store.compensator("x");
  EXPECT_FALSE(x.is_bypass());
  EXPECT_NEAR(x.correct(1.02 * -10.0), -10.0, 1e-3);
  EXPECT_TRUE(store.compensator("y").is_bypass());  // a bypass entry
  EXPECT_TRUE(store.compensator("z").is_bypass());  // no entry
}

TEST_F(ModelStoreTest, ABadFileIsRefusedAndTheOldModelStays) {
  ModelStore store;
  write(model_json(0.02));
  ASSERT_TRUE(store.load(path_).ok());
  model::AxisCompensator before = store.compensator("x");
  const double expected = before.correct(-15.3);

  const std::string good = model_json(0.05);
  for (const std::string& bad :
       {std::string("garbage"), good.substr(0, good.size() / 2),
        std::string(good).replace(good.find("\"output_bias\": ") + 15, 1, "null, \"x\": 1")}) {
    write(bad);
    const Status s = store.load(path_);
    ASSERT_FALSE(s.ok());
    ASSERT_TRUE(store.last_error().has_value());
    EXPECT_NE(store.last_error()->message().find("model.json"), std::string::npos);
    EXPECT_EQ(store.generation(), 1u);
    EXPECT_EQ(store.compensator("x").correct(-15.3), expected);
  }
  fs::remove(path_);
  EXPECT_NE(store.load(path_).error().what.find("cannot be opened"), std::string::npos);
  write(good);
  ASSERT_TRUE(store.load(path_).ok());
  EXPECT_FALSE(store.last_error().has_value());
  EXPECT_EQ(store.generation(), 2u);
  EXPECT_NE(store.compensator("x").correct(-15.3), expected);
}

TEST_F(ModelStoreTest, ASchemaTwoFileGivesOneGyroCompensatorAndNoAxisCompensators) {
  ModelStore store;
  const model::GyroModelFile file = testing::test_gyro_model_file();
  write(model::to_json(file));
  ASSERT_TRUE(store.load(path_, 3).ok()) << store.last_error()->message();
  EXPECT_TRUE(store.loaded());
  EXPECT_EQ(store.identity(), "model.json (test-gyro-v2)");
  EXPECT_EQ(store.gyro_axes(), 3U);
  EXPECT_TRUE(store.has_axis("z"));
  EXPECT_FALSE(store.trained_only_on_constant_rates());
  for (const char* axis : {"x", "y", "z"}) EXPECT_TRUE(store.compensator(axis).is_bypass());
  model::GyroCompensator loaded = store.gyro_compensator();
  ASSERT_NE(loaded.model(), nullptr);
  model::GyroCompensator direct(std::make_shared<const model::GyroModel>(file.model));
  const std::array<double, 3> raw = {12.5, -3.25, 7.0};
  const model::GyroOutput a = loaded.correct(raw, 0.0), b = direct.correct(raw, 0.0);
  EXPECT_EQ(a.rate_dps, b.rate_dps);
  EXPECT_TRUE(a.in_envelope);

  // A schema-1 file afterwards replaces it whole.
  write(model_json(0.02));
  ASSERT_TRUE(store.load(path_).ok());
  EXPECT_EQ(store.gyro_axes(), 0U);
  EXPECT_EQ(store.gyro_compensator().model(), nullptr);
  EXPECT_FALSE(store.compensator("x").is_bypass());
}

TEST_F(ModelStoreTest, AGyroModelMustFitTheFramesAxesAndSaysWhenItSawOnlyConstantRates) {
  ModelStore store;
  write(model::to_json(testing::test_gyro_model_file(/*trained_only_on_constant_rates=*/true)));
  const Status two = store.load(path_, 2);  // a three-axis model for a two-axis frame
  ASSERT_FALSE(two.ok());
  EXPECT_EQ(two.error().where, path_.string() + ": gyro.axes");
  EXPECT_NE(two.error().what.find("3 axes, the gyro's frame only 2"), std::string::npos);
  EXPECT_FALSE(store.loaded());

  model::GyroModelFile renamed = testing::test_gyro_model_file();
  renamed.axis_names = {"x", "z", "y"};
  write(model::to_json(renamed));
  const Status order = store.load(path_, 3);
  ASSERT_FALSE(order.ok());
  EXPECT_EQ(order.error().where, path_.string() + ": gyro.axes[1]");

  write(model::to_json(testing::test_gyro_model_file(true)));
  ASSERT_TRUE(store.load(path_, 3).ok());
  EXPECT_TRUE(store.trained_only_on_constant_rates());

  // Neither schema: the error names both versions.
  std::string future = model::to_json(testing::test_gyro_model_file());
  future.replace(future.find("\"schema_version\": 2"), 19, "\"schema_version\": 7");
  write(future);
  const Status v7 = store.load(path_, 3);
  ASSERT_FALSE(v7.ok());
  EXPECT_EQ(v7.error().where, path_.string() + ": schema_version");
  EXPECT_NE(v7.error().what.find("versions 1 and 2"), std::string::npos) << v7.error().what;
  EXPECT_EQ(store.generation(), 1U);  // the good load in between
}

TEST_F(ModelStoreTest, TheLoadReportNamesTheModelAndWarnsOfAnAxisTheFileLacks) {
  ModelStore store;
  write(model_json(0.02));  // x, and a bypass entry for y
  ASSERT_TRUE(store.load(path_, 3).ok());
  protocol::FrameLayout frame = config::resolved_frame_layout(config::FrameSettings{});
  ASSERT_NE(frame.field_for(protocol::FrameFieldRole::kRateZ), nullptr);
  const std::vector<ModelLogLine> lines = model_load_report(store, frame, false, "m.json");
  ASSERT_EQ(lines.size(), 2U);
  EXPECT_EQ(lines[0], (ModelLogLine{false,
                                    "model loaded: model.json (test) (generation 1); compensation "
                                    "is off"}));
  EXPECT_TRUE(lines[1].warning);
  EXPECT_NE(lines[1].text.find("no model for z"), std::string::npos);
  const PathModels models = path_models(store);
  EXPECT_EQ(models.gyro.model(), nullptr);
}

}  // namespace
}  // namespace gyrogate::gateway
