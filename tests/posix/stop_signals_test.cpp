// posix/stop_signals.hpp: a real SIGTERM raised at this process sets the flag instead of ending it.
#include "posix/stop_signals.hpp"

#include <signal.h>  // NOLINT(modernize-deprecated-headers): raise, sigaction

#include <gtest/gtest.h>

namespace {

TEST(StopSignals, SigtermSetsTheFlagAndTheProcessGoesOn) {
  struct sigaction before_int {
  }, before_term{};
  ASSERT_EQ(::sigaction(SIGINT, nullptr, &before_int), 0);
  ASSERT_EQ(::sigaction(SIGTERM, nullptr, &before_term), 0);
  const gyrogate::Status s = gyrogate::posix::install_stop_signal_handlers();
  ASSERT_TRUE(s) << s.error().message();
  EXPECT_FALSE(gyrogate::posix::stop_flag().load());
  ASSERT_EQ(::raise(SIGTERM), 0);  // the handler runs before raise returns
  EXPECT_TRUE(gyrogate::posix::stop_flag().load());
  // The other tests of this program get the default dispositions back.
  ::sigaction(SIGINT, &before_int, nullptr);
  ::sigaction(SIGTERM, &before_term, nullptr);
}

}  // namespace
