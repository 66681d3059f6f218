#include "posix/read_result.hpp"

#include <cerrno>

#include "posix/errno_text.hpp"

namespace gyrogate::posix {

ReadStatus read_status_from_errno(int error_number) {
  switch (error_number) {
    case EAGAIN:
#if EWOULDBLOCK != EAGAIN
    case EWOULDBLOCK:
#endif
      return ReadStatus::kWouldBlock;
    case EIO:
    case ENXIO:
    case ENODEV:
      return ReadStatus::kHangup;
    default:
      return ReadStatus::kError;
  }
}

std::string ReadResult::message() const {
  switch (status) {
    case ReadStatus::kData:
      return std::to_string(bytes) + " bytes";
    case ReadStatus::kWouldBlock:
      return "no data";
    case ReadStatus::kHangup:
      return error_number == 0 ? "device hung up (end of file)"
                               : "device hung up: " + describe_errno(error_number);
    case ReadStatus::kError:
      break;
  }
  return "read failed: " + describe_errno(error_number);
}

}  // namespace gyrogate::posix
