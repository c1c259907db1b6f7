#include "core/status.hpp"

namespace figurine::core {

const char* statusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "ok";
    case StatusCode::kInvalidArgument: return "invalid argument";
    case StatusCode::kOutOfRange: return "out of range";
    case StatusCode::kNotFound: return "not found";
    case StatusCode::kParseError: return "parse error";
    case StatusCode::kIoError: return "i/o error";
    case StatusCode::kUnsupported: return "unsupported";
    case StatusCode::kDeviceError: return "device error";
    case StatusCode::kNumerical: return "numerical failure";
    case StatusCode::kInternal: return "internal error";
  }
  return "unknown";
}

}  // namespace figurine::core
