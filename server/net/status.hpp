#pragma once
// gRPC statuses of the contract (animation.proto): one helper per code used, so call sites
// read as what they mean.
#include <grpcpp/support/status.h>

#include <cstdint>
#include <string>

namespace kinedyn::net {

inline grpc::Status invalid_argument(std::string m) {
  return {grpc::StatusCode::INVALID_ARGUMENT, std::move(m)};
}
inline grpc::Status not_found(std::string m) { return {grpc::StatusCode::NOT_FOUND, std::move(m)}; }
inline grpc::Status permission_denied(std::string m) {
  return {grpc::StatusCode::PERMISSION_DENIED, std::move(m)};
}
inline grpc::Status resource_exhausted(std::string m) {
  return {grpc::StatusCode::RESOURCE_EXHAUSTED, std::move(m)};
}
inline grpc::Status failed_precondition(std::string m) {
  return {grpc::StatusCode::FAILED_PRECONDITION, std::move(m)};
}
inline grpc::Status unauthenticated(std::string m) {
  return {grpc::StatusCode::UNAUTHENTICATED, std::move(m)};
}
inline grpc::Status unimplemented(std::string m) {
  return {grpc::StatusCode::UNIMPLEMENTED, std::move(m)};
}
inline grpc::Status unavailable(std::string m) {
  return {grpc::StatusCode::UNAVAILABLE, std::move(m)};
}
inline grpc::Status internal_error(std::string m) {
  return {grpc::StatusCode::INTERNAL, std::move(m)};
}

/// RESOURCE_EXHAUSTED for a session over its request rate (unary calls and Play commands say
/// the same): "request rate: session 3 is above 2000 requests/s (burst 4000)".
grpc::Status request_rate_exceeded(std::uint64_t session, double rate, int burst);

/// UNAUTHENTICATED for a request of a session that closed while it ran (CloseSession or the
/// idle reaper): "session 3 is closed".
grpc::Status session_closed(std::uint64_t session);

/// "INVALID_ARGUMENT" etc., for logs.
const char* status_code_name(grpc::StatusCode code);

}  // namespace kinedyn::net
