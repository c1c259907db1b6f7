// Status and Result<T>: how every module reports failure on bad external input.
// A Status carries an enum code and a message that names the field, the value and the rule,
// e.g. "waist_girth = 230 cm: above the largest figurine in the pool (148 cm)".
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <utility>

namespace figurine::core {

/// What kind of failure a Status reports.
enum class StatusCode {
  kOk,
  kInvalidArgument,  ///< a value or flag breaks a documented rule
  kOutOfRange,       ///< a value outside what the model or pool can reach
  kNotFound,         ///< a named thing (file, measurement, bone, size) does not exist
  kParseError,       ///< a file or string is not in the expected format
  kIoError,          ///< reading or writing a file failed
  kUnsupported,      ///< valid input that this implementation does not handle
  kDeviceError,      ///< the GPU / Vulkan driver reported an error
  kNumerical,        ///< a computation diverged (NaN, explosion)
  kInternal,         ///< a bug of ours
};

/// Short lower-case name of a code ("invalid argument").
const char* statusCodeName(StatusCode code);

/// Success or a coded failure with a human-readable message.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : m_code(code), m_message(std::move(message)) {}

  static Status ok() { return {}; }
  static Status invalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
  static Status outOfRange(std::string m) { return {StatusCode::kOutOfRange, std::move(m)}; }
  static Status notFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
  static Status parseError(std::string m) { return {StatusCode::kParseError, std::move(m)}; }
  static Status ioError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
  static Status unsupported(std::string m) { return {StatusCode::kUnsupported, std::move(m)}; }
  static Status deviceError(std::string m) { return {StatusCode::kDeviceError, std::move(m)}; }
  static Status numerical(std::string m) { return {StatusCode::kNumerical, std::move(m)}; }
  static Status internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

  bool isOk() const { return m_code == StatusCode::kOk; }
  explicit operator bool() const { return isOk(); }
  StatusCode code() const { return m_code; }
  const std::string& message() const { return m_message; }

  /// A copy whose message is prefixed with `context: ` (e.g. a file name).
  Status withContext(const std::string& context) const {
    if (isOk()) return *this;
    return {m_code, context + ": " + m_message};
  }

 private:
  StatusCode m_code = StatusCode::kOk;
  std::string m_message;
};

/// A value or the Status that explains why there is none.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : m_value(std::move(value)) {}  // NOLINT: implicit by design
  Result(Status status) : m_status(std::move(status)) {  // NOLINT: implicit by design
    assert(!m_status.isOk() && "a Result built from a Status must carry an error");
    if (m_status.isOk()) m_status = Status::internal("Result built from an OK status");
  }

  bool isOk() const { return m_value.has_value(); }
  explicit operator bool() const { return isOk(); }
  const Status& status() const { return m_status; }

  T& value() & { assert(isOk()); return *m_value; }
  const T& value() const& { assert(isOk()); return *m_value; }
  T&& value() && { assert(isOk()); return std::move(*m_value); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::optional<T> m_value;
  Status m_status;
};

}  // namespace figurine::core

/// Returns the Status of `expr` from the enclosing function when it is an error.
#define FIG_RETURN_IF_ERROR(expr)                          \
  do {                                                     \
    ::figurine::core::Status fig_status_ = (expr);         \
    if (!fig_status_.isOk()) return fig_status_;           \
  } while (false)

#define FIG_CONCAT_INNER_(a, b) a##b
#define FIG_CONCAT_(a, b) FIG_CONCAT_INNER_(a, b)
/// `FIG_ASSIGN_OR_RETURN(auto x, makeX());` unwraps a Result or returns its Status.
#define FIG_ASSIGN_OR_RETURN(lhs, expr) \
  FIG_ASSIGN_OR_RETURN_IMPL_(FIG_CONCAT_(fig_result_, __LINE__), lhs, expr)
#define FIG_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                               \
  if (!tmp.isOk()) return tmp.status();            \
  lhs = std::move(tmp).value()
