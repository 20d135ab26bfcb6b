#pragma once
// The substeps a garment needs (4.5 uses three per 1/30 s frame).  The explicit integrators
// diverge when a particle's spring frequency times the substep passes their limit
// (cloth_step.hpp, stability_number); the light corner particles of the shipped cape and apron
// are just past it at three (ω h = 2.06 and 2.09 > 2), so a world could not dress anyone in them.
#include "core/cloth/cloth_model.hpp"
#include "core/cloth/cloth_settings.hpp"

namespace kinedyn {

/// `settings` with the fewest substeps, at least settings.substeps and at most
/// kMaxStableSubsteps, that pass check_stability; settings unchanged when they already do.
/// Throws check_stability's Error when even the maximum does not.
ClothStepSettings stable_step_settings(const ClothModel& model, ClothStepSettings settings);

/// Four times the chapter's three: past this a garment's material is wrong for the frame rate.
inline constexpr int kMaxStableSubsteps = 12;

}  // namespace kinedyn
