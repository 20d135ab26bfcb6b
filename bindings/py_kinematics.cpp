// Forward kinematics with numpy arrays out.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>

#include "bindings.hpp"
#include "convert.hpp"
#include "core/kinematics/forward_kinematics.hpp"
#include "core/kinematics/limb_ik.hpp"

namespace py = pybind11;

namespace kinedyn::bind {

namespace {

py::array_t<double> stack(const std::vector<Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t(3)});
  auto r = a.mutable_unchecked<2>();
  for (size_t i = 0; i < v.size(); ++i) r(i, 0) = v[i].x, r(i, 1) = v[i].y, r(i, 2) = v[i].z;
  return a;
}

py::array_t<double> stack(const std::vector<Mat3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t(3), py::ssize_t(3)});
  auto r = a.mutable_unchecked<3>();
  for (size_t i = 0; i < v.size(); ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r(i, j, k) = at(v[i], j, k);
  return a;
}

void check_state(const Model& m, const BodyState& s) {
  if (s.q.size() != m.dof_count() || s.qd.size() != m.dof_count())
    throw Error("state has " + std::to_string(s.q.size()) + " angles; the model has " +
                std::to_string(m.dof_count()) + " DOFs");
  if (!s.q.allFinite() || !s.qd.allFinite()) throw Error("state has NaN or Inf");
}

}  // namespace

void bind_kinematics(py::module_& m) {
  m.def(
      "forward_kinematics",
      [](const Model& model, const BodyState& state, const std::optional<Eigen::VectorXd>& qdd,
         const std::optional<Eigen::Vector3d>& root_lin_acc,
         const std::optional<Eigen::Vector3d>& root_ang_acc) {
        check_state(model, state);
        Kinematics k(model);
        forward_kinematics(model, state, k);
        forward_velocities(model, state, k);
        BodyAcceleration acc = BodyAcceleration::zero(model);
        if (qdd) {
          if (qdd->size() != model.dof_count()) throw Error("qdd has the wrong size");
          acc.qdd = *qdd;
        }
        if (root_lin_acc) acc.root_linear = from_eigen(*root_lin_acc);
        if (root_ang_acc) acc.root_angular = from_eigen(*root_ang_acc);
        forward_accelerations(model, state, acc, k);
        py::dict out;
        out["rotation"] = stack(k.rotation);
        out["origin"] = stack(k.origin);
        out["com"] = stack(k.com);
        out["angular_velocity"] = stack(k.angular_velocity);
        out["linear_velocity"] = stack(k.linear_velocity);
        out["angular_acceleration"] = stack(k.angular_acceleration);
        out["linear_acceleration"] = stack(k.linear_acceleration);
        out["dof_axis"] = stack(k.dof_axis);
        out["body_com"] = to_np(k.body_com);
        out["body_mass"] = k.body_mass;
        return out;
      },
      py::arg("model"), py::arg("state"), py::arg("qdd") = py::none(),
      py::arg("root_linear_acceleration") = py::none(),
      py::arg("root_angular_acceleration") = py::none(),
      "World poses, velocities and accelerations of every segment (dict of numpy arrays).");

  m.def(
      "solve_limb_ik",
      [](const Model& model, LimbId limb, const Eigen::Matrix3d& base_rotation,
         const Eigen::Vector3d& base_origin, const Eigen::Vector3d& position,
         const Eigen::Matrix3d& orientation, double swivel) {
        if (!base_rotation.allFinite() || !orientation.allFinite() || !std::isfinite(swivel))
          throw Error("IK target has NaN or Inf");
        LimbTarget t{from_eigen(position), mat_from_eigen(orientation), swivel};
        const LimbIkResult r =
            solve_limb_ik(model, limb, mat_from_eigen(base_rotation), from_eigen(base_origin), t);
        py::dict out;
        out["angles"] = r.angles;
        out["reachable"] = r.reachable;
        out["within_limits"] = r.within_limits;
        return out;
      },
      py::arg("model"), py::arg("limb"), py::arg("base_rotation"), py::arg("base_origin"),
      py::arg("position"), py::arg("orientation"), py::arg("swivel"),
      "Analytic 7-DOF limb IK (3.3.1): angles in the limb's DOF order, reachable, within_limits.");

  m.def(
      "limb_swivel",
      [](const Model& model, const BodyState& state, LimbId limb) {
        check_state(model, state);
        Kinematics k(model);
        forward_kinematics(model, state, k);
        return limb_swivel(model, limb, k);
      },
      py::arg("model"), py::arg("state"), py::arg("limb"), "Swivel angle of a limb, rad.");
}

}  // namespace kinedyn::bind
