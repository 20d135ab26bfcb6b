#include "core/dynamics/mass_matrix.hpp"

#include <string>

#include "core/common/error.hpp"
#include "core/dynamics/composite_inertia.hpp"
#include "core/dynamics/input_checks.hpp"
#include "core/dynamics/inverse_dynamics.hpp"
#include "core/kinematics/kinematics_cache.hpp"

namespace kinedyn {

namespace {

// S_jᵀ (momentum of k): coordinate j's unit twist against the momentum of k's subtree.
inline double twist_dot_momentum(const DynamicsWorkspace& ws, int j, int k) {
  return glm::dot(ws.motion_angular[j], ws.momentum_angular[k]) +
         glm::dot(ws.motion_linear[j], ws.momentum_linear[k]);
}

}  // namespace

void prepare_mass_matrix(const Model& model, const BodyState& state, const BodyLoads* loads,
                         DynamicsWorkspace& ws) {
  check_workspace(model, ws);
  check_state(model, state);
  check_loads(model, loads);
  cached_forward_kinematics(model, state, ws.kin);
  update_segment_inertias(model, loads, ws);
  composite_inertias(model, loads, ws);
  coordinate_momenta(model, ws);
}

const Eigen::MatrixXd& mass_matrix(const Model& model, const BodyState& state,
                                   const BodyLoads* loads, Base base, DynamicsWorkspace& ws) {
  prepare_mass_matrix(model, state, loads, ws);
  return assemble_mass_matrix(model, base, ws);
}

const Eigen::MatrixXd& assemble_mass_matrix(const Model& model, Base base, DynamicsWorkspace& ws) {
  check_workspace(model, ws);
  Eigen::MatrixXd& H = ws.H;
  const bool floating = base == Base::Floating;
  if (!floating && ws.H_has_root) H.topRows(kRootDofs).setZero(), H.leftCols(kRootDofs).setZero();
  ws.H_has_root = floating;
  double* h = H.data();
  const Eigen::Index stride = H.outerStride();
  const Vec3* w = ws.motion_angular.data();
  const Vec3* v = ws.motion_linear.data();
  const int* begin = ws.supporting_begin.data();
  const int* support = ws.supporting_coordinates.data();
  for (int d = 0; d < model.dof_count(); ++d) {
    const int k = velocity_index(d);
    const Vec3 K = ws.momentum_angular[k];
    const Vec3 L = ws.momentum_linear[k];
    double* column = h + k * stride;
    // The root's unit twists are world axes: its rows are k's momentum itself.
    if (floating)
      for (int c = 0; c < 3; ++c) {
        column[c] = h[c * stride + k] = L[c];
        column[3 + c] = h[(3 + c) * stride + k] = K[c];
      }
    for (int i = begin[d]; i < begin[d + 1]; ++i) {
      const int j = support[i];
      const double x =
          w[j].x * K.x + w[j].y * K.y + w[j].z * K.z + v[j].x * L.x + v[j].y * L.y + v[j].z * L.z;
      column[j] = x;
      h[j * stride + k] = x;
    }
  }
  if (floating)
    for (int r = 0; r < kRootDofs; ++r)
      for (int c = 0; c < 3; ++c) {
        H(c, r) = ws.momentum_linear[r][c];
        H(3 + c, r) = ws.momentum_angular[r][c];
      }
  // Entries between coordinates on different branches (an arm DOF and a leg DOF) are zero by
  // structure: zeroed when the workspace is built and never written, so not touched here.
  check_finite_result(H, "mass matrix");
  return H;
}

double mass_matrix_entry(const DynamicsWorkspace& ws, int row, int col) {
  const int sr = ws.coordinate_segment[row], sc = ws.coordinate_segment[col];
  if (is_ancestor_or_self(ws, sr, sc)) return twist_dot_momentum(ws, row, col);
  if (is_ancestor_or_self(ws, sc, sr)) return twist_dot_momentum(ws, col, row);
  return 0.0;
}

void mass_matrix_block(const DynamicsWorkspace& ws, std::span<const int> rows,
                       std::span<const int> cols, Eigen::Ref<Eigen::MatrixXd> out) {
  if (out.rows() != static_cast<Eigen::Index>(rows.size()) ||
      out.cols() != static_cast<Eigen::Index>(cols.size()))
    throw Error("mass_matrix_block: output is " + std::to_string(out.rows()) + "x" +
                std::to_string(out.cols()) + ", expected " + std::to_string(rows.size()) + "x" +
                std::to_string(cols.size()));
  const int nv = ws.coordinate_count();
  for (int idx : rows)
    if (idx < 0 || idx >= nv)
      throw Error("mass_matrix_block: row index " + std::to_string(idx) + " outside [0, " +
                  std::to_string(nv) + ")");
  for (int idx : cols)
    if (idx < 0 || idx >= nv)
      throw Error("mass_matrix_block: column index " + std::to_string(idx) + " outside [0, " +
                  std::to_string(nv) + ")");
  for (size_t r = 0; r < rows.size(); ++r)
    for (size_t c = 0; c < cols.size(); ++c) out(r, c) = mass_matrix_entry(ws, rows[r], cols[c]);
}

}  // namespace kinedyn
