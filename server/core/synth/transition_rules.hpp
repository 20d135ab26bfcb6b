#pragma once
// The acceptance rules of the motion synthesizer (dissertation 3.4.2, 3.4.3), on the
// constraints of the current action where it is cut (its end, or now) and of the next action
// at its start:
//  * blend:   C_l1(Ttotal1) = C_l2(0) for every part l ∈ {root, right_foot, left_foot,
//             right_hand, left_hand};
//  * connect: C_root1(Ttotal1) = C_root2(0), and some limb l is supporting at both ends (the
//             base of the connective action; the root counts when both have it supporting).
#include <array>
#include <string>

#include "core/synth/connective_action.hpp"
#include "core/synth/transition.hpp"

namespace kinedyn::synth {

struct RuleCheck {
  RejectReason reason = RejectReason::None;  // None: allowed
  std::string message;                       // why not, naming the part and both constraints
};

/// With `explain` false the message stays empty (nothing allocates: the tick path's checks).
RuleCheck check_blend(const PartConstraints& current_end, const PartConstraints& next_start,
                      const std::string& current_name, const std::string& next_name,
                      bool explain = true);
RuleCheck check_connect(const PartConstraints& current_end, const PartConstraints& next_start,
                        const std::string& current_name, const std::string& next_name,
                        bool explain = true);

}  // namespace kinedyn::synth
