// Errors as values: the result type returned at every boundary of the model library.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace gyrogate {

// What went wrong and where. `where` names the input element (a JSON path such as
// "axes[1].output_weights[3]", a file and line, a parameter name); `what` says which
// constraint it violated, with the value and the bound where there is one.
struct Error {
  std::string where;
  std::string what;

  [[nodiscard]] std::string message() const { return where.empty() ? what : where + ": " + what; }
};

// Either a T or an Error. Access value() only after checking ok(); a caller must look.
template <typename T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : state_(std::move(value)) {}      // NOLINT(runtime/explicit)
  Expected(Error error) : state_(std::move(error)) {}  // NOLINT(runtime/explicit)

  [[nodiscard]] bool ok() const { return std::holds_alternative<T>(state_); }
  explicit operator bool() const { return ok(); }

  [[nodiscard]] const T& value() const& { return std::get<T>(state_); }
  [[nodiscard]] T& value() & { return std::get<T>(state_); }
  [[nodiscard]] T&& value() && { return std::get<T>(std::move(state_)); }
  [[nodiscard]] const Error& error() const { return std::get<Error>(state_); }

 private:
  std::variant<T, Error> state_;
};

// For operations that return nothing but may fail.
struct Done {};
using Status = Expected<Done>;

}  // namespace gyrogate
