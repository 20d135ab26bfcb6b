#include "core/cloth/cloth_integrator.hpp"

#include "core/cloth/cloth_forces.hpp"
#include "core/common/cpu_dispatch.hpp"

namespace kinedyn {

namespace {

/// Puts attached particles where their segments are at frame fraction s, moving with them.
void place_attached(const ClothModel& model, double frame_dt, double s, std::vector<Vec3>& x,
                    std::vector<Vec3>& v, const ClothWorkspace& ws) {
  for (size_t k = 0; k < model.attachments.size(); ++k) {
    const int p = model.attachments[k].particle;
    x[p] = ws.pin_begin[k] + (ws.pin_end[k] - ws.pin_begin[k]) * s;
    v[p] = (ws.pin_end[k] - ws.pin_begin[k]) * (1.0 / frame_dt);
  }
}

}  // namespace

KINEDYN_FMA_CLONES void integrate_substep(const ClothModel& model, const ClothStepSettings& st,
                                          double s0, double s1, ClothState& s, ClothWorkspace& ws) {
  const int n = model.particle_count();
  const double h = (s1 - s0) * st.frame_dt;
  place_attached(model, st.frame_dt, s0, s.x, s.v, ws);
  if (st.integrator == ClothIntegrator::Euler) {
    cloth_accelerations(model, st, s.x, s.v, s, ws, ws.acc);
    Vec3* x = s.x.data();
    Vec3* v = s.v.data();
    const Vec3* a = ws.acc.data();
    for (int i = 0; i < n; ++i) {
      v[i] += a[i] * h;
      x[i] += v[i] * h;
    }
  } else {
    // Classical RK4: k1 at (x0, v0); k2, k3 at the midpoint; k4 at the end.
    for (int i = 0; i < n; ++i) {
      ws.x0[i] = s.x[i], ws.v0[i] = s.v[i];
      ws.sum_dx[i] = Vec3(0.0), ws.sum_dv[i] = Vec3(0.0);
    }
    const double stage_h[4] = {0.0, 0.5 * h, 0.5 * h, h};
    const double stage_s[4] = {s0, 0.5 * (s0 + s1), 0.5 * (s0 + s1), s1};
    const double weight[4] = {1.0, 2.0, 2.0, 1.0};
    // (xt, vt) holds the current stage's point; acc / vt its derivative.
    for (int i = 0; i < n; ++i) ws.xt[i] = ws.x0[i], ws.vt[i] = ws.v0[i];
    for (int k = 0; k < 4; ++k) {
      if (k > 0) {
        for (int i = 0; i < n; ++i) {
          const Vec3 dx = ws.vt[i], dv = ws.acc[i];  // the previous stage's derivative
          ws.xt[i] = ws.x0[i] + dx * stage_h[k];
          ws.vt[i] = ws.v0[i] + dv * stage_h[k];
        }
      }
      place_attached(model, st.frame_dt, stage_s[k], ws.xt, ws.vt, ws);
      cloth_accelerations(model, st, ws.xt, ws.vt, s, ws, ws.acc);
      for (int i = 0; i < n; ++i) {
        ws.sum_dx[i] += ws.vt[i] * weight[k];
        ws.sum_dv[i] += ws.acc[i] * weight[k];
      }
    }
    for (int i = 0; i < n; ++i) {
      s.x[i] = ws.x0[i] + ws.sum_dx[i] * (h / 6.0);
      s.v[i] = ws.v0[i] + ws.sum_dv[i] * (h / 6.0);
    }
  }
  place_attached(model, st.frame_dt, s1, s.x, s.v, ws);
}

}  // namespace kinedyn
