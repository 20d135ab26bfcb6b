#pragma once
// The collision stage of a tick (DESIGN.md "data flow of one tick", step 3; dissertation 2.3.3:
// "after the integration, collision detection and response are performed"), for any number of
// figures, in a fixed order of stages:
//
//  1. shapes: each figure's capsules posed by its kinematics, and its bounding box;
//  2. broad phase: overlapping boxes, sort and sweep (broad_phase.hpp);
//  3. narrow phase: capsule pairs of overlapping figures (collision_detection.hpp) and capsules
//     of every figure near the floor against it (ground_contact.hpp); each contact is marked
//     persisting if the same contact was found at the previous step;
//  4. impulse response: each figure in contact gets its inverse inertia (floating, or held at
//     its supporting feet), the contacts' Jacobians and M⁻¹ Jᵀ, and the sequential-impulse
//     solver (collision_solver.hpp) changes the figures' velocities;
//     A standing figure struck by another whose impulse its soles cannot hold tips about the
//     support polygon's edge (impulse_tipping.hpp): its velocities keep the held part, and
//     tipping(i) reports the rotation for its simulator to carry on;
//  5. positional correction: a free figure (no supporting feet) in the floor is first taken
//     out of it through its own inverse inertia, its root and joints displaced
//     (ground_depenetration.hpp); then figures are translated apart and off the floor
//     (collision_position_correction.hpp); the states' root positions move.
//
// Deterministic: the contact list follows the broad phase's sorted pairs and the segments'
// order, the figures are visited by index, so the same inputs give the same contacts, impulses
// and states, bit for bit.  Buffers keep their capacity between steps: after a warm-up (or
// reserve()) a step allocates nothing, unless it meets more contacts or a new kind of model.
#include <memory>
#include <span>
#include <vector>

#include "core/common/parallel_for.hpp"
#include "core/sim/broad_phase.hpp"
#include "core/sim/collision_contact.hpp"
#include "core/sim/collision_inverse_inertia.hpp"
#include "core/sim/collision_position_correction.hpp"
#include "core/sim/collision_reaction.hpp"
#include "core/sim/collision_settings.hpp"
#include "core/sim/collision_solver.hpp"
#include "core/sim/impulse_tipping.hpp"

namespace kinedyn {

/// One character as the collision stage sees it; filled by the caller each step.  A figure must
/// keep its index from one step to the next for contacts to be seen as persisting.
struct CollisionFigure {
  const Model* model = nullptr;
  BodyState* state = nullptr;
  const BodyLoads* loads = nullptr;        // carried loads (may be null)
  const Kinematics* kinematics = nullptr;  // forward_kinematics positions of *state
  SupportingSegments support;              // feet the ground holds (none: falling / airborne)
  // The figure's own inverse inertia workspace, built for its model (may be null: the stage's
  // shared one of the model is used).  The stage prepares the figure's impulse response in it,
  // overwriting what it held; when every figure in contact has one, their preparations run
  // concurrently on step()'s runner.
  InverseInertia* inertia = nullptr;
  // inertia->dynamics.H already holds the floating-base H of *state with *loads (the
  // simulator's of the state it ended its step in, mass_matrix_rotation.hpp): the stage does not
  // compute it again.  Only for a figure without support (a free body).
  bool inertia_has_mass_matrix = false;
  // Fallen (CharacterSimulation::fell): without support it lies on the floor, braced against it
  // and taken out of it through its joints (CollisionSettings::ground_joint_impedance,
  // ground_depenetration.hpp).  A figure off its feet for a moment (an impulse, a thrown one
  // not yet fallen) meets the floor on free joints and is lifted whole.
  bool fallen = false;
};

class CollisionPipeline {
 public:
  explicit CollisionPipeline(const CollisionSettings& settings = {});

  /// Validates (kinedyn::Error naming the field) and replaces the settings.
  void set_settings(const CollisionSettings& settings);
  const CollisionSettings& settings() const { return settings_; }

  /// Sizes every buffer for up to `figures` figures of `model` and `contacts` contacts, so that
  /// steps within those numbers allocate nothing from the first one on.
  void reserve(const Model& model, int figures, int contacts);

  /// Stages 1–3 only: find the contacts, change nothing.  Throws kinedyn::Error for a figure
  /// with a null model, state or kinematics, kinematics that do not match the state's root, or
  /// an invalid support.
  void detect(std::span<const CollisionFigure> figures, ParallelRunner* runner = nullptr);

  /// All stages.  Changes the velocities of figures in contact and translates their roots; the
  /// figures' kinematics are then stale by correction(i) (rotations unchanged), and those of
  /// free figures touching the floor by their depenetration (root and joint angles displaced):
  /// rerun forward_kinematics (adding the correction to the origins suffices for a figure with
  /// support or without ground contacts).  With a `runner`, the work of
  /// separate figures (posing their capsules, preparing their inverse inertias and contact
  /// rows) and of separate islands of contacts (collision_solver.hpp, solve_contact_set) runs
  /// on its threads; the results are bitwise those without one.
  void step(std::span<const CollisionFigure> figures, ParallelRunner* runner = nullptr);

  /// Results of the last detect / step.
  std::span<const Contact> contacts() const { return contacts_; }
  std::span<const FigurePair> pairs() const { return pairs_; }
  std::span<const WorldCapsule> capsules(int figure) const;
  const Aabb& bounds(int figure) const { return boxes_[figure]; }
  Vec3 correction(int figure) const { return translation_[figure]; }
  /// The tipping rotation the last step gave a standing figure (tips == false: none).
  const TippingImpulse& tipping(int figure) const { return tipping_[figure]; }
  /// Indices into contacts() of the contacts of one figure, after step() (ascending).
  std::span<const int> contact_indices(int figure) const;
  /// Appends the reaction forces on `figure` of its persisting contacts (collision_reaction.hpp)
  /// after step(); O(its contacts).  Returns the number appended.
  int append_reaction_forces(int figure, double dt, std::vector<ExternalForce>& out) const;
  /// Largest overlap left after the last step's correction between figures that touched or
  /// moved, and of free figures with the floor (m, <= 0 when none, -Inf when nothing touched).
  double remaining_overlap() const { return remaining_overlap_; }

 private:
  InverseInertia& inverse_inertia_for(const Model& model);
  void build_rows(std::span<const CollisionFigure> figures, ParallelRunner* runner);
  void build_figure_rows(std::span<const CollisionFigure> figures, int figure, InverseInertia& inv);
  void solve(ParallelRunner* runner);
  int island_of(int figure);
  void tip_struck_figures(std::span<const CollisionFigure> figures);
  void depenetrate_free_figures(std::span<const CollisionFigure> figures, ParallelRunner* runner);
  Bracing bracing(std::span<const CollisionFigure> figures, int figure) const;

  CollisionSettings settings_;
  BroadPhase broad_;
  std::span<const FigurePair> pairs_;
  std::vector<char> pair_touching_;  // per pair: had a contact at this step
  std::vector<WorldCapsule> capsules_;
  std::vector<int> first_capsule_;  // per figure, into capsules_, plus the end
  std::vector<Aabb> boxes_;
  std::vector<Contact> contacts_;
  std::vector<ContactKey> previous_keys_, current_keys_;
  std::vector<ContactRow> rows_;  // never shrinks, so its matrices keep their storage
  std::vector<int> contact_start_, contact_index_, fill_cursor_;  // contacts per figure
  std::vector<Eigen::VectorXd> velocities_;
  std::vector<char> involved_;
  std::vector<int> involved_list_;  // figures in contact, ascending
  // Islands of the solver: figures joined by figure–figure contacts (union–find parents), the
  // contacts of each island in contact order ([island_start_[k], island_start_[k + 1]) of
  // island_contacts_).
  std::vector<int> island_parent_, island_id_, island_start_, island_contacts_;
  std::vector<CorrectionFigure> correction_figures_;
  std::vector<Vec3> translation_;
  std::vector<TippingImpulse> tipping_;
  Eigen::VectorXd figure_impulse_;  // Σ Jᵀ P of one figure's contacts
  CorrectionWorkspace correction_ws_;
  std::vector<std::unique_ptr<InverseInertia>> inertias_;  // one per model seen
  double remaining_overlap_ = 0.0;
};

}  // namespace kinedyn
