#include "gateway/fault_monitor.hpp"

#include <gtest/gtest.h>

namespace gyrogate::gateway {
namespace {

using protocol::CanFaultCode;
using std::chrono::milliseconds;

TEST(FaultMonitorTest, ConditionRaisesOnceAndClearsWithAnErrorReset) {
  FaultMonitor m;
  const auto t0 = FaultMonitor::Clock::now();
  const auto raised = m.raise(CanFaultCode::kGyroDeviceLost, 1, t0);
  ASSERT_TRUE(raised);
  EXPECT_EQ(raised->fault_code, CanFaultCode::kGyroDeviceLost);
  EXPECT_EQ(raised->fault_events, 1);
  EXPECT_EQ(raised->fault_detail, 1U);
  EXPECT_EQ(raised->error_register, protocol::kCanErrorRegisterGeneric |
                                        protocol::kCanErrorRegisterCommunication |
                                        protocol::kCanErrorRegisterManufacturer);
  EXPECT_FALSE(m.raise(CanFaultCode::kGyroDeviceLost, 2, t0));  // already active: no frame
  EXPECT_TRUE(m.any_active());
  const auto cleared = m.clear(CanFaultCode::kGyroDeviceLost);
  ASSERT_TRUE(cleared);
  EXPECT_EQ(cleared->fault_code, CanFaultCode::kNone);
  EXPECT_EQ(cleared->error_register, 0);
  EXPECT_FALSE(m.any_active());
  EXPECT_FALSE(m.clear(CanFaultCode::kGyroDeviceLost));  // not active: no frame
}

TEST(FaultMonitorTest, ClearingOneOfTwoFaultsReportsTheOneStillActive) {
  FaultMonitor m;
  const auto t0 = FaultMonitor::Clock::now();
  ASSERT_TRUE(m.raise(CanFaultCode::kModelRejected, 1, t0));
  ASSERT_TRUE(m.raise(CanFaultCode::kGyroTimeout, 0, t0));
  const auto f = m.clear(CanFaultCode::kGyroTimeout);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->fault_code, CanFaultCode::kModelRejected);
  EXPECT_EQ(f->fault_events, 2);
  EXPECT_EQ(f->error_register,
            protocol::kCanErrorRegisterGeneric | protocol::kCanErrorRegisterManufacturer);
}

TEST(FaultMonitorTest, EventsHoldForOneSecondAfterTheLastOne) {
  FaultMonitor m;
  const auto t0 = FaultMonitor::Clock::now();
  ASSERT_TRUE(m.raise_event(CanFaultCode::kCanOverrun, 5, t0));
  EXPECT_FALSE(m.raise_event(CanFaultCode::kCanOverrun, 9, t0 + milliseconds(600)));
  EXPECT_FALSE(m.tick(t0 + milliseconds(1500)));  // 900 ms after the last drop
  const auto f = m.tick(t0 + milliseconds(1600));
  ASSERT_TRUE(f);
  EXPECT_EQ(f->fault_code, CanFaultCode::kNone);
  EXPECT_FALSE(m.active(CanFaultCode::kCanOverrun));
  // Conditions never clear by time.
  ASSERT_TRUE(m.raise(CanFaultCode::kGyroStatus, 4, t0));
  EXPECT_FALSE(m.tick(t0 + std::chrono::hours(1)));
  EXPECT_TRUE(m.active(CanFaultCode::kGyroStatus));
}

}  // namespace
}  // namespace gyrogate::gateway
