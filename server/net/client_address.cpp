#include "net/client_address.hpp"

namespace kinedyn::net {

std::string client_address(const std::string& peer) {
  for (const char* scheme : {"ipv4:", "ipv6:"}) {
    const std::string prefix = scheme;
    if (peer.compare(0, prefix.size(), prefix) != 0) continue;
    std::string host = peer.substr(prefix.size());
    // Percent-encoded brackets (some gRPC versions): "%5B::1%5D:50312".
    for (auto [encoded, plain] : {std::pair{"%5B", "["}, std::pair{"%5D", "]"}})
      for (auto at = host.find(encoded); at != std::string::npos; at = host.find(encoded))
        host.replace(at, 3, plain);
    if (const auto colon = host.rfind(':'); colon != std::string::npos) host.erase(colon);
    if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
      host = host.substr(1, host.size() - 2);
    return host;
  }
  return peer;
}

}  // namespace kinedyn::net
