#include "core/cloth/stable_substeps.hpp"

#include <algorithm>

#include "core/cloth/cloth_step.hpp"
#include "core/common/error.hpp"

namespace kinedyn {

ClothStepSettings stable_step_settings(const ClothModel& model, ClothStepSettings settings) {
  // Raise the count one at a time and let check_stability judge each: the limit stays in one
  // place (cloth_step.cpp).  Spawn-time only, and at most a few tries for a real garment.
  const int first = settings.substeps;
  for (int n = first; n < std::max(first, kMaxStableSubsteps); ++n) {
    settings.substeps = n;
    try {
      check_stability(model, settings);
      return settings;
    } catch (const Error&) {
    }
  }
  settings.substeps = std::max(first, kMaxStableSubsteps);
  check_stability(model, settings);
  return settings;
}

}  // namespace kinedyn
