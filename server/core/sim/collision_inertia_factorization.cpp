#include "core/sim/collision_inertia_factorization.hpp"

#include <cmath>

#include "core/dynamics/generalized_coordinates.hpp"

namespace kinedyn {

InertiaFactorization::InertiaFactorization(const Model& model) {
  const int nv = kRootDofs + model.dof_count();
  parent.assign(nv, -1);
  for (int k = 1; k < kRootDofs; ++k) parent[k] = k - 1;
  // The last coordinate of each segment's joint chain: the root's for the pelvis.
  std::vector<int> last(model.segments.size(), kRootDofs - 1);
  for (int s = 1; s < model.segment_count(); ++s) {
    const Segment& seg = model.segments[s];
    int above = last[seg.parent];
    for (int d = seg.first_dof; d < seg.first_dof + seg.dof_count; ++d) {
      parent[velocity_index(d)] = above;
      above = velocity_index(d);
    }
    last[s] = above;
  }
  LD = Eigen::MatrixXd::Zero(nv, nv);
  row_begin.assign(nv + 1, 0);
  for (int k = 0; k < nv; ++k) {
    row_begin[k] = static_cast<int>(ancestor.size());
    for (int i = parent[k]; i >= 0; i = parent[i]) ancestor.push_back(i);
  }
  row_begin[nv] = static_cast<int>(ancestor.size());
  l.assign(ancestor.size(), 0.0);
  inverse_d.assign(nv, 0.0);
}

bool InertiaFactorization::factorize(const Eigen::MatrixXd& H) {
  const int nv = static_cast<int>(parent.size());
  // In place on the compressed rows: D on LD's diagonal, row k of L in l[row_begin[k], …) (its
  // ancestors nearest first).  The ancestors of the m-th ancestor i of k are the rest of k's
  // row, so the update of row i by row k runs over two contiguous ranges.  The same operations
  // in the same order as on the dense ancestor entries: bitwise the same factors.
  for (int k = 0; k < nv; ++k) {
    LD(k, k) = H(k, k);
    for (int e = row_begin[k]; e < row_begin[k + 1]; ++e) l[e] = H(k, ancestor[e]);
  }
  for (int k = nv - 1; k >= 0; --k) {
    const double d = LD(k, k);
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const int end = row_begin[k + 1];
    for (int m = row_begin[k]; m < end; ++m) {
      const int i = ancestor[m];
      const double a = l[m] / d;
      LD(i, i) -= a * l[m];
      double* li = l.data() + row_begin[i];
      for (int t = m + 1; t < end; ++t) *li++ -= a * l[t];
      l[m] = a;
    }
  }
  for (int k = 0; k < nv; ++k) inverse_d[k] = 1.0 / LD(k, k);
  return true;
}

void InertiaFactorization::solve_in_place(Eigen::Ref<Eigen::VectorXd> x) const {
  const int nv = static_cast<int>(parent.size());
  // Lᵀ y = b, leaves first: a coordinate is final once every descendant (a larger index) has
  // passed its share up the chain.  Jacobian columns are zero off one chain: skip the zeros.
  for (int k = nv - 1; k >= 0; --k) {
    const double xk = x[k];
    if (xk == 0.0) continue;
    for (int e = row_begin[k]; e < row_begin[k + 1]; ++e) x[ancestor[e]] -= l[e] * xk;
  }
  for (int k = 0; k < nv; ++k) x[k] *= inverse_d[k];
  // L x = z, root first.
  for (int k = 0; k < nv; ++k) {
    double xk = x[k];
    for (int e = row_begin[k]; e < row_begin[k + 1]; ++e) xk -= l[e] * x[ancestor[e]];
    x[k] = xk;
  }
}

}  // namespace kinedyn
