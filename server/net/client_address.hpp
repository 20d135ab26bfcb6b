#pragma once
// Who a client is, for the per-client session cap (ServerOptions::max_sessions_per_client):
// the address a request came from without its port, so that every connection of one process
// or one host counts together.  gRPC peers read "ipv4:127.0.0.1:50312", "ipv6:[::1]:50312"
// or "unix:/path".
#include <string>

namespace kinedyn::net {

/// "ipv4:10.0.0.7:50312" → "10.0.0.7", "ipv6:[::1]:50312" → "::1"; anything else as given.
std::string client_address(const std::string& peer);

}  // namespace kinedyn::net
