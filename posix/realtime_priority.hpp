// The calling thread's scheduling policy: SCHED_FIFO at a priority, for the gateway's serial
// thread (GatewayOptions::realtime_priority) and its control thread (one below). Called by the
// thread itself when it starts; a refusal is not fatal (the caller logs it and runs on with the
// normal policy).
#pragma once

namespace gyrogate::posix {

// SCHED_FIFO at `priority` (1..99) for the calling thread: 0, or the error number
// (pthread_setschedparam's: EPERM without CAP_SYS_NICE or RLIMIT_RTPRIO >= priority).
[[nodiscard]] int request_fifo_priority(int priority);

}  // namespace gyrogate::posix
