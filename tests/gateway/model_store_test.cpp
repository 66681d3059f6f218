#include "gateway/model_store.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include <gtest/gtest.h>

#include "model/elm.hpp"
#include "model/training/elm_training.hpp"

namespace gyrogate::gateway {
namespace {

namespace fs = std::filesystem;

std::string model_json(double scale_error) {
  model::Dataset d;
  d.inputs.resize(30, 1);
  d.targets.resize(30);
  for (int i = 0; i < 30; ++i) {
    d.targets(i) = -20.0 + i;
    d.inputs(i, 0) = (1.0 + scale_error) * d.targets(i);
  }
  model::ElmSpec spec;
  spec.hidden_neurons = 3;
  model::AxisModel x{"x", model::train_elm(d, model::InputLayout{}, spec).value(), {}};
  x.training.method = "test";
  return model::to_json(model::ModelFile{{x, model::AxisModel{"y", std::nullopt, {}}}});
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
  model::Compensator x = store.compensator("x");
  EXPECT_FALSE(x.is_bypass());
  EXPECT_NEAR(x.correct(1.02 * -10.0), -10.0, 1e-3);
  EXPECT_TRUE(store.compensator("y").is_bypass());  // a bypass entry
  EXPECT_TRUE(store.compensator("z").is_bypass());  // no entry
}

TEST_F(ModelStoreTest, ABadFileIsRefusedAndTheOldModelStays) {
  ModelStore store;
  write(model_json(0.02));
  ASSERT_TRUE(store.load(path_).ok());
  model::Compensator before = store.compensator("x");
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

}  // namespace
}  // namespace gyrogate::gateway
