#include "net/random_hex.hpp"

#include <sys/random.h>

#include <cerrno>
#include <cstddef>

namespace kinedyn::net {

bool random_hex128(std::string& out) {
  unsigned char bytes[16];
  std::size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = getrandom(bytes + got, sizeof bytes - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    got += static_cast<std::size_t>(n);
  }
  static const char* hex = "0123456789abcdef";
  out.clear();
  for (unsigned char b : bytes) {
    out += hex[b >> 4];
    out += hex[b & 15u];
  }
  return true;
}

}  // namespace kinedyn::net
