#include "core/synth/transition_rules.hpp"

namespace kinedyn::synth {

RuleCheck check_blend(const PartConstraints& a, const PartConstraints& b, const std::string& an,
                      const std::string& bn, bool explain) {
  RuleCheck r;
  for (int p = 0; p < kClipPartCount; ++p) {
    if (a[p] == b[p]) continue;
    if (!explain) {
      r.reason = RejectReason::ConstraintMismatch;
      return r;
    }
    if (r.reason == RejectReason::None) {
      r.reason = RejectReason::ConstraintMismatch;
      r.message = "blend needs the same constraints on the root and all limbs (3.4.2):";
    } else {
      r.message += ";";
    }
    r.message += std::string(" ") + clip_part_name(static_cast<ClipPart>(p)) + " is " +
                 constraint_name(a[p]) + " at the end of " + an + " but " + constraint_name(b[p]) +
                 " at the start of " + bn;
  }
  if (r.reason != RejectReason::None) r.message += " (CONNECT may be accepted)";
  return r;
}

RuleCheck check_connect(const PartConstraints& a, const PartConstraints& b, const std::string& an,
                        const std::string& bn, bool explain) {
  RuleCheck r;
  const int root = static_cast<int>(ClipPart::Root);
  if (a[root] != b[root]) {
    r.reason = RejectReason::RootMismatch;
    if (!explain) return r;
    r.message = std::string("connect needs the same root condition (3.4.3): the root is ") +
                constraint_name(a[root]) + " at the end of " + an + " but " +
                constraint_name(b[root]) + " at the start of " + bn;
    return r;
  }
  for (int p = 0; p < kClipPartCount; ++p)
    if (a[p] == Constraint::Supporting && b[p] == Constraint::Supporting) return r;
  r.reason = RejectReason::NoCommonSupport;
  if (!explain) return r;
  r.message = "connect needs a limb supporting at the end of " + an + " and at the start of " + bn +
              " (3.4.3): none is";
  return r;
}

}  // namespace kinedyn::synth
