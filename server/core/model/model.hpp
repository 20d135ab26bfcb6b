#pragma once
// The articulated human body model (dissertation 2.3.1): a tree of rigid segments rooted at
// the pelvis (6-DOF floating root), each connected to its parent by 1–3 revolute DOFs in a
// fixed axis order.  A Model is immutable after it is built and shared by every character of
// its kind; per-character state lives in BodyState (state.hpp).
//
// Frames: a segment's frame has its origin at its joint and, with all joint angles zero, the
// same axes as the world (Y up, character facing +Z, +X to the character's left).
#include <array>
#include <string>
#include <vector>

#include "core/math/rotation.hpp"
#include "core/model/mass_properties.hpp"
#include "core/model/shape.hpp"
#include "core/model/strength.hpp"

namespace kinedyn {

struct Dof {
  std::string name;                 // "<joint>_<axis>", e.g. "r_shoulder_z"
  int segment = -1;                 // the child segment this DOF moves
  Axis axis = Axis::X;              // rotation axis in the joint frame
  double lower = 0.0, upper = 0.0;  // joint limits, rad
  JointStrength strength;
};

struct Segment {
  std::string name;
  std::string joint;       // name of the joint to the parent ("root" for the pelvis)
  int parent = -1;         // index of the parent segment; -1 for the root
  Vec3 joint_offset{0.0};  // joint position in the parent's frame
  int first_dof = 0;       // this segment's DOFs are [first_dof, first_dof + dof_count)
  int dof_count = 0;
  MassProperties body;        // mass, com and inertia about the com, segment frame
  Capsule capsule;            // collision shape, segment frame
  std::vector<Shape> shapes;  // the geometry `body` was integrated from
  std::vector<int> children;
};

enum class LimbId { RightLeg = 0, LeftLeg = 1, RightArm = 2, LeftArm = 3 };
inline constexpr int kLimbCount = 4;
const char* limb_name(LimbId id);

/// A 7-DOF limb (3.3.1): 3-DOF root joint (hip / shoulder), 1-DOF middle joint (knee /
/// elbow), 3-DOF end joint (ankle / wrist).  The end effector is the end segment's origin.
struct Limb {
  LimbId id = LimbId::RightLeg;
  std::array<int, 3> segments{};  // upper (thigh / upper arm), lower, end (foot / hand)
  std::array<int, 7> dofs{};      // root 3, middle 1, end 3, in joint order
  int base_segment = 0;           // parent of the upper segment (pelvis / chest)
};

/// A contact vertex of a foot sole, in its segment's frame (the support polygon's source).
struct SoleVertex {
  int segment = -1;
  Vec3 point{0.0};
};

struct Model {
  std::string name;
  double height = 0.0;            // m, standing height (sole to vertex)
  double mass = 0.0;              // kg, total
  std::vector<Segment> segments;  // topological order: parent index < child index
  std::vector<Dof> dofs;
  std::array<Limb, kLimbCount> limbs{};
  std::vector<SoleVertex> sole;
  std::array<int, 3> back_dofs{};     // the back joint used by active control (2.5.2)
  double standing_root_height = 0.0;  // pelvis origin height with all angles zero, soles on y=0

  int dof_count() const { return static_cast<int>(dofs.size()); }
  int segment_count() const { return static_cast<int>(segments.size()); }
  /// Index of a segment or DOF by name, -1 when there is none.
  int find_segment(const std::string& name) const;
  int find_dof(const std::string& name) const;
  const Limb& limb(LimbId id) const { return limbs[static_cast<int>(id)]; }
};

/// Parses a model in the JSON model format (data/models/README.md), building mass
/// properties from the shapes, scaled to `height` and `mass` (the file's, unless overridden
/// by values > 0).  Throws kinedyn::Error naming the source and the reason.
Model parse_model_json(const std::string& text, const std::string& source_name, double height = 0.0,
                       double mass = 0.0);
Model load_model_file(const std::string& path, double height = 0.0, double mass = 0.0);

/// The shipped default humanoid (data/models/humanoid.json), 1.75 m and 70 kg by default.
std::string default_model_path();
Model default_humanoid(double height = 0.0, double mass = 0.0);

}  // namespace kinedyn
