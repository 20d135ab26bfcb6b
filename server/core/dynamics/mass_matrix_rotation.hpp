#pragma once
// The floating-base mass matrix (eq. 2.10) of a figure turned rigidly about a vertical axis and
// moved (a placement: a world's character is simulated in its clip's frame and collided in the
// world, core/world/placement.hpp).  The root's velocities are world vectors and its angular
// rows are about the pelvis origin (generalized_coordinates.hpp), so the turned figure's
// velocities are v' = B v with B = diag(R, R, I), the joints' unchanged, and the kinetic energy
// ½ vᵀ H v is the same:
//     H' = B H Bᵀ
// (the translation does not enter).  O(n) and no kinematics, against mass_matrix's FK,
// composite inertias and O(n·depth) entries: the collision stage takes the simulator's H of the
// state it ended the step in this way instead of recomputing it (the same H to rounding).
#include <Eigen/Core>

#include "core/math/types.hpp"

namespace kinedyn {

/// out = B H Bᵀ, B = diag(R, R, I) (R a rotation); H (6 + n) × (6 + n) symmetric, out resized
/// only when its shape differs.  `out` must not be `H`.  Exactly symmetric.
void rotate_mass_matrix(const Eigen::MatrixXd& H, const Mat3& R, Eigen::MatrixXd& out);

}  // namespace kinedyn
