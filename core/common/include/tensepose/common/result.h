// Result<T, E>: a value, or the error saying why there is none. The one value-or-error type of
// core and protocol: core's tp::Result<T> is Result<T, tp::Status> (tensepose/core/status.h) and
// protocol's tp::protocol::Result<T> is Result<T, protocol::Error> (tensepose/protocol/error.h).
// Each layer keeps its own error type (core's codes know nothing of the wire's), so sharing the
// template here, below both, keeps them independent (core/common/README.md).
#pragma once

#include <utility>
#include <variant>

namespace tp::common {

template <typename T, typename E>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(E error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool is_ok() const { return std::holds_alternative<T>(v_); }
  explicit operator bool() const { return is_ok(); }
  // The error; E's default value when there is a value (for tp::Status, the ok status).
  const E& error() const {
    static const E kNone{};
    return is_ok() ? kNone : std::get<E>(v_);
  }
  T& value() & { return std::get<T>(v_); }
  const T& value() const& { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, E> v_;
};

}  // namespace tp::common
