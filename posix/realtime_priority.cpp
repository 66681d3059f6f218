#include "posix/realtime_priority.hpp"

#include <pthread.h>
#include <sched.h>

namespace gyrogate::posix {

int request_fifo_priority(int priority) {
  sched_param param{};
  param.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
}

}  // namespace gyrogate::posix
