// Errors for setup and I/O (content files, descriptors): a Result<T> holds a value or an Error.
// The simulation step never throws and never returns Result: it reports flags (STYLE.md §6).
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace sim {

enum class ErrorCode {
  InvalidArgument,  ///< a caller passed a value out of range
  NotFound,         ///< a named thing (anatomy, device, file) does not exist
  Parse,            ///< a file is not well formed (JSON, STL, OBJ)
  Invalid,          ///< a file is well formed but its content is wrong (path + reason)
  Io,               ///< the operating system refused a read or write
};

/// What went wrong, for a person: the message names the file, the place in it and the reason.
struct Error {
  ErrorCode code = ErrorCode::Invalid;
  std::string message;
};

/// A value or an Error. Check ok() before value().
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}
  Result(Error error) : v_(std::move(error)) {}

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  T* operator->() { return &std::get<0>(v_); }
  const T* operator->() const { return &std::get<0>(v_); }
  T& operator*() { return value(); }
  const Error& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

/// Result of an operation with no value.
struct Ok {};
using Status = Result<Ok>;

inline Error MakeError(ErrorCode code, std::string message) { return Error{code, std::move(message)}; }

}  // namespace sim
