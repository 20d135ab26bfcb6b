#pragma once
// The joint-space mass matrix H(θ) of eqs. 2.8 and 2.10 (Δτ = H Δθ̈), by the composite-rigid-
// body algorithm: H(j, k) = S_jᵀ I_c S_k, where S is a coordinate's unit twist and I_c the
// composite inertia of the subtree moved by the deeper of the two coordinates (zero when
// neither subtree contains the other).  O(n·depth) for the whole matrix; once the composites
// are known any entry costs O(1), so the controller's submatrices (rows of a composite joint ×
// columns of the arm, back or pelvis coordinates) come without forming H — the dissertation's
// column-at-a-time use of H (ref. [44]).  Layout: generalized_coordinates.hpp.
#include <span>

#include "core/dynamics/body_loads.hpp"
#include "core/dynamics/dynamics_workspace.hpp"

namespace kinedyn {

/// H, (6 + n) × (6 + n), symmetric, written to ws.H (returned).  With a fixed base the root's
/// rows and columns are left zero and ws.H.bottomRightCorner(n, n) is the fixed-base matrix.
/// Also leaves what prepare_mass_matrix leaves.  Velocities in `state` are not read.
const Eigen::MatrixXd& mass_matrix(const Model& model, const BodyState& state,
                                   const BodyLoads* loads, Base base, DynamicsWorkspace& ws);

/// mass_matrix without its preparation: H from what prepare_mass_matrix, or zmp_derivatives
/// with a valid ZMP (it computes the same composite inertias and momenta), left in `ws` for the
/// same state and loads.  Bitwise mass_matrix's result for them, without recomputing them.
const Eigen::MatrixXd& assemble_mass_matrix(const Model& model, Base base, DynamicsWorkspace& ws);

/// O(n): FK positions, composite inertias and the coordinates' momenta, all that
/// mass_matrix_entry / mass_matrix_block read.
void prepare_mass_matrix(const Model& model, const BodyState& state, const BodyLoads* loads,
                         DynamicsWorkspace& ws);

/// One entry H(row, col) (generalized indices), after prepare_mass_matrix or mass_matrix.
double mass_matrix_entry(const DynamicsWorkspace& ws, int row, int col);

/// out = H(rows, cols), after prepare_mass_matrix or mass_matrix.  Throws kinedyn::Error for an
/// index out of range or an `out` of the wrong shape.
void mass_matrix_block(const DynamicsWorkspace& ws, std::span<const int> rows,
                       std::span<const int> cols, Eigen::Ref<Eigen::MatrixXd> out);

}  // namespace kinedyn
