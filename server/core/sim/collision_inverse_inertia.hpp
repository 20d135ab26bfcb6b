#pragma once
// A figure's generalized inverse inertia, the operator of the impulse response Δv = M⁻¹ Jᵀ p
// (2.3.3: "the velocity changes are computed by solving the linear equation"; DESIGN.md, "an
// impulse changes velocities at once").
//
//  - Unsupported (floating): M⁻¹ = H⁻¹, H the floating-base mass matrix of eq. 2.10 (with the
//    figure's carried loads), applied through its tree factorization
//    (collision_inertia_factorization.hpp), column by column.
//  - Supported: the supporting segments (feet on the ground) are held still by the ground, so
//    the velocity change must satisfy G Δv = 0, G the stacked 6-row Jacobians of those
//    segments (angular velocity and the velocity of the sole centre).  The impulse-momentum
//    equations H Δv = f + Gᵀ Λ with that constraint give
//        Λ  = −(G H⁻¹ Gᵀ)⁺ G H⁻¹ f      (the impulse the ground supplies)
//        Δv = M_c⁻¹ f,   M_c⁻¹ = H⁻¹ − H⁻¹ Gᵀ (G H⁻¹ Gᵀ)⁺ G H⁻¹
//    the formula of DESIGN.md's "rooted at the supporting foot" read for one or two feet.
//    (G H⁻¹ Gᵀ)⁻¹ comes from a Cholesky factorization when its pivots are within 1e-10 of each
//    other; otherwise the pseudo-inverse (eigen-decomposition, eigenvalues under 1e-10 of the
//    largest dropped) keeps it well defined when the feet's constraints are dependent; since
//    range(G H⁻¹ Gᵀ) = range(G), G Δv = 0 still holds exactly.  The ground is taken as able to
//    supply any Λ (bilateral): whether the foot would in fact lift or slip under it is for the
//    simulator to judge from Λ (SupportImpulse), as it judges tipping from the ZMP.
//
// Only M⁻¹ F for a few columns is ever needed, never M⁻¹ itself: with Y = H⁻¹ Gᵀ kept,
// M_c⁻¹ F = H⁻¹ F − Y (G H⁻¹ Gᵀ)⁺ Yᵀ F.  All buffers are sized when the workspace is built;
// preparing and applying allocate nothing.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <array>
#include <span>

#include "core/dynamics/body_loads.hpp"
#include "core/dynamics/dynamics_workspace.hpp"
#include "core/sim/collision_inertia_factorization.hpp"

namespace kinedyn {

/// The segments the ground holds still (supporting feet), at most kMax.
struct SupportingSegments {
  static constexpr int kMax = 4;
  std::array<int, kMax> segment{-1, -1, -1, -1};
  int count = 0;

  /// Adds a segment; kinedyn::Error when full.  (Validity against a model is checked where it
  /// is used: check_support.)
  void add(int s);
  bool contains(int s) const;
  std::span<const int> view() const { return {segment.data(), static_cast<size_t>(count)}; }
};

/// Throws kinedyn::Error for a supporting segment out of range or given twice.
void check_support(const Model& model, const SupportingSegments& support);

/// The impulse the ground supplies to one supporting segment, at its sole centre.
struct SupportImpulse {
  int segment = -1;
  Vec3 point{0.0};   // world: the mean of the segment's sole vertices (its origin if none)
  Vec3 force{0.0};   // N·s, world
  Vec3 moment{0.0};  // N·m·s about `point`, world
};

struct InverseInertia {
  static constexpr int kMaxRows = 6 * SupportingSegments::kMax;
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRows, kMaxRows>;
  using SmallCols = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRows, 6>;

  explicit InverseInertia(const Model& model);

  const Model* model = nullptr;  // the model it was sized for
  int coordinate_count = 0;      // 6 + n
  DynamicsWorkspace dynamics;    // H (dynamics.H) and FK positions (dynamics.kin) of the state
  InertiaFactorization factor;   // H = Lᵀ D L along the kinematic tree
  SupportingSegments support;
  bool ready = false;  // the last prepare_inverse_inertia succeeded (H positive definite)
  std::array<Vec3, SupportingSegments::kMax> support_point{};
  int constraint_rows = 0;           // 6 × support.count
  int constraint_rank = 0;           // rank of G H⁻¹ Gᵀ kept by the pseudo-inverse
  Eigen::MatrixXd G;                 // kMaxRows × (6 + n), rows [0, constraint_rows) used
  Eigen::MatrixXd Y;                 // (6 + n) × kMaxRows: H⁻¹ Gᵀ
  Small A_pinv;                      // (G H⁻¹ Gᵀ)⁺
  Eigen::LLT<Small> small_cholesky;  // tried first: G H⁻¹ Gᵀ is positive definite but for
  Eigen::SelfAdjointEigenSolver<Small> eigen;  // degenerate stances, which the eigen-
                                               // decomposition handles
  SmallCols scratch_rows, scratch_rows2;       // Yᵀ F and A⁺ Yᵀ F
  // Scratch of apply_impulse (impulse_response.hpp).
  Eigen::Matrix<double, 3, Eigen::Dynamic> jacobian;               // 3 × (6 + n)
  Eigen::VectorXd generalized_impulse, velocity_change, velocity;  // 6 + n
  // Scratch of tip_from_impulse (impulse_tipping.hpp).
  Eigen::VectorXd rigid_momentum, tip_correction;  // 6 + n
  Eigen::MatrixXd impeded;                         // H with the joints' impedance, (6 + n)²
};

/// Muscle tension at an impact (the joint impedance of prepare_inverse_inertia).  `joints`: every
/// joint resists with −s H_jj Δθ̇_j.  `chain`: the joints from `chain_segment` up to the root
/// (the joints that hold that segment to the trunk and the trunk to the pelvis) resist with
/// s_chain more: a striking limb braced at impact, whose effective mass at the fist is then
/// the arm's and the trunk's, not the hand's alone, while the legs stay free.
struct Bracing {
  double joints = 0.0;     // s >= 0, every joint
  double chain = 0.0;      // s_chain >= 0, the joints of the chain
  int chain_segment = -1;  // the chain's end segment; -1: no chain
};

/// Computes H for the state (and loads, may be null), factorizes it and builds the support
/// constraint.  `joint_impedance` s >= 0: the muscles of a braced figure resist an impact, each
/// joint with an impulsive torque −s H_jj Δθ̇_j (internal, so momentum is unchanged), i.e. the
/// operator of H + s diag(H_jj) on the joint rows.  0: free joints, the rag-doll response; large:
/// the figure is struck as one rigid body.  Returns false (and leaves the workspace unusable) only
/// if H is not positive definite, which a valid model never gives.  Throws kinedyn::Error for a
/// state with NaN or Inf, or a workspace / support that does not fit the model.
bool prepare_inverse_inertia(const Model& model, const BodyState& state, const BodyLoads* loads,
                             const SupportingSegments& support, InverseInertia& ws,
                             double joint_impedance = 0.0);
/// The same with a braced chain (Bracing); kinedyn::Error also for a chain segment out of range
/// or a negative / non-finite impedance.
bool prepare_inverse_inertia(const Model& model, const BodyState& state, const BodyLoads* loads,
                             const SupportingSegments& support, InverseInertia& ws,
                             const Bracing& bracing);

/// prepare_inverse_inertia for a state whose H the caller has already put in ws.dynamics.H (the
/// simulator's, turned into the world: mass_matrix_rotation.hpp; with the same loads), `kin`
/// its forward kinematics (for the support points).  ws.dynamics' other contents are not those
/// of the state: apply_inverse_inertia and support_impulses may follow, not tip_from_impulse.
bool prepare_inverse_inertia_given_mass_matrix(const Model& model, const Kinematics& kin,
                                               const SupportingSegments& support,
                                               InverseInertia& ws, const Bracing& bracing = {});

/// out = M⁻¹ F, F with (6 + n) rows and at most 6 columns (a generalized impulse, or Jᵀ).
void apply_inverse_inertia(InverseInertia& ws, const Eigen::Ref<const Eigen::MatrixXd>& F,
                           Eigen::Ref<Eigen::MatrixXd> out);

/// The ground's share Λ = −(G H⁻¹ Gᵀ)⁺ Yᵀ f of a generalized impulse f, per supporting segment
/// (out.size() must be at least support.count; returns the count written).
int support_impulses(InverseInertia& ws, const Eigen::Ref<const Eigen::VectorXd>& f,
                     std::span<SupportImpulse> out);

}  // namespace kinedyn
