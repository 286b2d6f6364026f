// Result<T>: a value or an error message, returned across the public API instead of exceptions.
// Bad outside data (files, options, parameters) becomes an Error whose message names the item
// and where it is ("accessors[12]: count 0"); broken internal contracts are asserts.
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace spherig {

// An error message meant for a person: what is wrong and where.
struct Error {
  std::string message;
};

// Either a T or an Error. Check ok() before value().
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}
  Result(Error error) : state_(std::move(error)) {}

  // True when a value is held.
  bool ok() const { return std::holds_alternative<T>(state_); }
  explicit operator bool() const { return ok(); }

  // The value; only valid when ok().
  T& value() & { assert(ok()); return std::get<T>(state_); }
  const T& value() const& { assert(ok()); return std::get<T>(state_); }
  T&& value() && { assert(ok()); return std::get<T>(std::move(state_)); }

  // The error; only valid when !ok().
  const Error& error() const { assert(!ok()); return std::get<Error>(state_); }

 private:
  std::variant<T, Error> state_;
};

// Success with no value, or an Error.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error.message)), failed_(true) {}

  bool ok() const { return !failed_; }
  explicit operator bool() const { return ok(); }
  // The message; empty when ok().
  const std::string& message() const { return error_; }

 private:
  std::string error_;
  bool failed_ = false;
};

}  // namespace spherig
