#pragma once
// Unguessable identifiers: session tokens and the server's instance id.
#include <string>

namespace kinedyn::net {

/// 128 bits from the kernel's CSPRNG (getrandom(2), the source of /dev/urandom) as 32 hex
/// digits in `out`; false when getrandom fails.  std::random_device is not used: what it draws
/// from is the library's choice.
bool random_hex128(std::string& out);

}  // namespace kinedyn::net
