#pragma once
// What a stream asked to see (frames.proto, Subscription), as a comparable key: subscribers with
// equal kinds get the same encoded bytes.
#include <grpcpp/support/status.h>

#include <tuple>
#include <vector>

#include "core/world/ids.hpp"
#include "kinedyn/v1/frames.pb.h"

namespace kinedyn::net {

struct SubscriptionKind {
  v1::PoseEncoding encoding = v1::POSE_ENCODING_QUANTIZED;
  v1::ClothDetail cloth = v1::CLOTH_DETAIL_NONE;
  bool diagnostics = false;
  std::vector<world::CharacterId> characters;  // ascending, unique; empty: all
  bool target = false;                         // the target motion too (Frame.targets)
  v1::ClothEncoding cloth_encoding = v1::CLOTH_ENCODING_FULL;

  bool includes(world::CharacterId id) const;
  bool operator<(const SubscriptionKind& o) const {
    return std::tie(encoding, cloth, diagnostics, characters, target, cloth_encoding) <
           std::tie(o.encoding, o.cloth, o.diagnostics, o.characters, o.target, o.cloth_encoding);
  }
  bool operator==(const SubscriptionKind& o) const {
    return std::tie(encoding, cloth, diagnostics, characters, target, cloth_encoding) ==
           std::tie(o.encoding, o.cloth, o.diagnostics, o.characters, o.target, o.cloth_encoding);
  }
};

/// Checks the enums (INVALID_ARGUMENT naming `field`.pose_encoding / .cloth / .cloth_encoding) and
/// normalises the character list.  Whether the characters exist is the caller's check.
grpc::Status parse_subscription(const v1::Subscription& in, const char* field,
                                SubscriptionKind& out);

}  // namespace kinedyn::net
