#include "net/subscription.hpp"

#include <algorithm>
#include <string>

#include "net/status.hpp"

namespace kinedyn::net {

bool SubscriptionKind::includes(world::CharacterId id) const {
  return characters.empty() || std::binary_search(characters.begin(), characters.end(), id);
}

grpc::Status parse_subscription(const v1::Subscription& in, const char* field,
                                SubscriptionKind& out) {
  const std::string f = field;
  if (in.pose_encoding() == v1::POSE_ENCODING_UNSPECIFIED)
    return invalid_argument(f +
                            ".pose_encoding: required (POSE_ENCODING_FULL, _QUANTIZED or _NONE)");
  if (!v1::PoseEncoding_IsValid(in.pose_encoding()))
    return invalid_argument(f + ".pose_encoding: unknown value " +
                            std::to_string(in.pose_encoding()));
  if (!v1::ClothDetail_IsValid(in.cloth()))
    return invalid_argument(f + ".cloth: unknown value " + std::to_string(in.cloth()));
  if (!v1::ClothEncoding_IsValid(in.cloth_encoding()))
    return invalid_argument(f + ".cloth_encoding: unknown value " +
                            std::to_string(in.cloth_encoding()) +
                            " (CLOTH_ENCODING_FULL or _QUANTIZED)");
  out.encoding = in.pose_encoding();
  out.cloth = in.cloth();
  out.diagnostics = in.diagnostics();
  out.target = in.target();
  out.cloth_encoding = in.cloth_encoding();
  out.characters.assign(in.character_ids().begin(), in.character_ids().end());
  std::sort(out.characters.begin(), out.characters.end());
  out.characters.erase(std::unique(out.characters.begin(), out.characters.end()),
                       out.characters.end());
  return grpc::Status::OK;
}

}  // namespace kinedyn::net
