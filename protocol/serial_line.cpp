#include "protocol/serial_line.hpp"

namespace gyrogate::protocol {

std::string_view to_string(Parity parity) {
  switch (parity) {
    case Parity::kNone:
      return "none";
    case Parity::kEven:
      return "even";
    case Parity::kOdd:
      return "odd";
  }
  return "?";
}

}  // namespace gyrogate::protocol
