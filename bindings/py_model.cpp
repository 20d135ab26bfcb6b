// Models: load, inspect, mass properties, strength.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "core/model/model.hpp"
#include "core/model/state.hpp"

namespace py = pybind11;

namespace kinedyn::bind {

void bind_model(py::module_& m) {
  py::enum_<Axis>(m, "Axis").value("X", Axis::X).value("Y", Axis::Y).value("Z", Axis::Z);
  py::enum_<LimbId>(m, "Limb")
      .value("RIGHT_LEG", LimbId::RightLeg)
      .value("LEFT_LEG", LimbId::LeftLeg)
      .value("RIGHT_ARM", LimbId::RightArm)
      .value("LEFT_ARM", LimbId::LeftArm);

  py::class_<Segment>(m, "Segment")
      .def_readonly("name", &Segment::name)
      .def_readonly("joint", &Segment::joint)
      .def_readonly("parent", &Segment::parent)
      .def_property_readonly("offset", [](const Segment& s) { return to_np(s.joint_offset); })
      .def_readonly("first_dof", &Segment::first_dof)
      .def_readonly("dof_count", &Segment::dof_count)
      .def_property_readonly("mass", [](const Segment& s) { return s.body.mass; })
      .def_property_readonly("com", [](const Segment& s) { return to_np(s.body.com); })
      .def_property_readonly("inertia", [](const Segment& s) { return to_np(s.body.inertia); })
      .def_property_readonly("capsule", [](const Segment& s) {
        return py::make_tuple(to_np(s.capsule.p0), to_np(s.capsule.p1), s.capsule.radius);
      });

  py::class_<Dof>(m, "Dof")
      .def_readonly("name", &Dof::name)
      .def_readonly("segment", &Dof::segment)
      .def_property_readonly("axis", [](const Dof& d) { return "xyz"[static_cast<int>(d.axis)]; })
      .def_readonly("lower", &Dof::lower)
      .def_readonly("upper", &Dof::upper)
      .def(
          "max_torque",
          [](const Dof& d, double q, double qd) { return max_torque(d.strength, q, qd); },
          py::arg("q"), py::arg("qd"), "τmax(θ, θ̇) of eq. 2.2, N·m")
      .def(
          "min_torque",
          [](const Dof& d, double q, double qd) { return min_torque(d.strength, q, qd); },
          py::arg("q"), py::arg("qd"), "τmin(θ, θ̇) of eq. 2.2, N·m");

  py::class_<Model, std::shared_ptr<Model>>(m, "Model")
      .def_static(
          "load",
          [](const std::string& path, double height, double mass) {
            return std::make_shared<Model>(load_model_file(path, height, mass));
          },
          py::arg("path"), py::arg("height") = 0.0, py::arg("mass") = 0.0,
          "Load a JSON model file; height / mass > 0 override the file's.")
      .def_static(
          "default",
          [](double height, double mass) {
            return std::make_shared<Model>(default_humanoid(height, mass));
          },
          py::arg("height") = 0.0, py::arg("mass") = 0.0)
      .def_static(
          "parse",
          [](const std::string& text, const std::string& source, double height, double mass) {
            return std::make_shared<Model>(parse_model_json(text, source, height, mass));
          },
          py::arg("text"), py::arg("source") = "<string>", py::arg("height") = 0.0,
          py::arg("mass") = 0.0)
      .def_readonly("name", &Model::name)
      .def_readonly("height", &Model::height)
      .def_readonly("mass", &Model::mass)
      .def_readonly("standing_root_height", &Model::standing_root_height)
      .def_readonly("segments", &Model::segments)
      .def_readonly("dofs", &Model::dofs)
      .def_property_readonly("dof_count", &Model::dof_count)
      .def_property_readonly("segment_count", &Model::segment_count)
      .def("find_segment", &Model::find_segment)
      .def("find_dof", &Model::find_dof)
      .def("limb_segments", [](const Model& mo, LimbId id) { return mo.limb(id).segments; })
      .def("limb_dofs", [](const Model& mo, LimbId id) { return mo.limb(id).dofs; })
      .def_property_readonly("back_dofs", [](const Model& mo) { return mo.back_dofs; })
      .def_property_readonly("sole", [](const Model& mo) {
        py::list out;
        for (const auto& v : mo.sole) out.append(py::make_tuple(v.segment, to_np(v.point)));
        return out;
      });

  py::class_<BodyState>(m, "BodyState")
      .def(py::init([](const Model& mo) { return BodyState::standing(mo); }), py::arg("model"),
           "Standing at rest at the origin, facing +Z.")
      .def_property(
          "root_position", [](const BodyState& s) { return to_np(s.root_position); },
          [](BodyState& s, const Eigen::Vector3d& v) { s.root_position = from_eigen(v); })
      .def_property(
          "root_orientation", [](const BodyState& s) { return quat_to_np(s.root_orientation); },
          [](BodyState& s, const Eigen::Vector4d& q) { s.root_orientation = quat_from_wxyz(q); },
          "unit quaternion (w, x, y, z)")
      .def_property(
          "root_linear_velocity", [](const BodyState& s) { return to_np(s.root_linear_velocity); },
          [](BodyState& s, const Eigen::Vector3d& v) { s.root_linear_velocity = from_eigen(v); })
      .def_property(
          "root_angular_velocity",
          [](const BodyState& s) { return to_np(s.root_angular_velocity); },
          [](BodyState& s, const Eigen::Vector3d& v) { s.root_angular_velocity = from_eigen(v); })
      .def_readwrite("q", &BodyState::q)
      .def_readwrite("qd", &BodyState::qd);
}

}  // namespace kinedyn::bind
