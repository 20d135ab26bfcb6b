// The controller + simulator through a clip (the experiments of 2.6), and keyframed actions.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "core/action/keyframed_action.hpp"
#include "core/sim/clip_run.hpp"

namespace py = pybind11;

namespace kinedyn::bind {

namespace {

const char* reason_name(ControlReason r) {
  switch (r) {
    case ControlReason::None:
      return "none";
    case ControlReason::Comfort:
      return "comfort";
    case ControlReason::Balance:
      return "balance";
  }
  return "?";
}

py::dict part(const PartControl& p) {
  py::dict d;
  d["reason"] = reason_name(p.reason);
  d["joint_segment"] = p.joint_segment;
  d["magnitude"] = p.magnitude;
  return d;
}

py::dict state_dict(const BodyState& s) {
  py::dict d;
  d["root_position"] = to_np(s.root_position);
  d["root_orientation"] = quat_to_np(s.root_orientation);
  d["q"] = s.q;
  d["qd"] = s.qd;
  return d;
}

}  // namespace

void bind_sim(py::module_& m) {
  m.def(
      "load_keyframed_action",
      [](const std::string& path, const Model& model) {
        return std::make_shared<Clip>(load_keyframed_action(path, model));
      },
      py::arg("path"), py::arg("model"),
      "Bake a kinedyn-keyframes/1 action file into a 30 Hz clip for the model.");

  m.def(
      "run_clip",
      [](const Model& model, const Clip& clip, double hand_load_kg,
         const std::vector<py::dict>& impulses, bool dynamic_control, const std::string& tracking,
         int frames) {
        RunInput in;
        in.clip = &clip;
        in.hand_load_kg = hand_load_kg;
        in.frames = frames;
        in.settings.dynamic_control = dynamic_control;
        if (tracking == "pd")
          in.settings.tracking.law = TrackingLaw::Pd;
        else if (tracking != "ferguson")
          throw Error("tracking must be 'ferguson' or 'pd', not '" + tracking + "'");
        for (const py::dict& d : impulses) {
          TimedImpulse t;
          t.frame = d["frame"].cast<int>();
          const std::string seg = d["segment"].cast<std::string>();
          t.segment = model.find_segment(seg);
          if (t.segment < 0) throw Error("impulse: unknown segment '" + seg + "'");
          t.local_point = from_eigen(d["point"].cast<Eigen::Vector3d>());
          t.impulse = from_eigen(d["impulse"].cast<Eigen::Vector3d>());
          in.impulses.push_back(t);
        }
        const std::vector<RunFrame> run = [&] {
          py::gil_scoped_release release;
          return run_clip(model, in);
        }();
        py::list out;
        for (const RunFrame& f : run) {
          py::dict d;
          d["time"] = f.time;
          d["state"] = state_dict(f.state);
          d["desired"] = state_dict(f.desired);
          d["regime"] = regime_name(f.regime);
          d["passive"] = f.passive;
          d["arms"] = part(f.arms);
          d["back"] = part(f.back);
          d["pelvis"] = part(f.pelvis);
          d["torque"] = f.torque;
          d["stress"] = f.stress;
          d["tau_max"] = f.tau_max;
          d["tau_min"] = f.tau_min;
          d["delta_passive"] = f.delta_passive;
          d["delta_arms"] = f.delta_arms;
          d["delta_back"] = f.delta_back;
          d["delta_pelvis"] = f.delta_pelvis;
          d["max_stress_ratio"] = f.max_stress_ratio;
          d["stressed_dofs"] = f.stressed_dofs;
          d["supported"] = f.supported;
          d["balanced"] = f.balanced;
          d["zmp"] = py::make_tuple(f.zmp.x, f.zmp.y);
          d["mmp"] = py::make_tuple(f.mmp.x, f.mmp.y);
          py::list poly;
          for (const auto& p : f.support_polygon) poly.append(py::make_tuple(p.x, p.y));
          d["support_polygon"] = poly;
          d["step_us"] = f.step_us;
          out.append(d);
        }
        return out;
      },
      py::arg("model"), py::arg("clip"), py::arg("hand_load_kg") = 0.0,
      py::arg("impulses") = std::vector<py::dict>{}, py::arg("dynamic_control") = true,
      py::arg("tracking") = "ferguson", py::arg("frames") = -1,
      "Run one character through a clip from its first frame (controller + simulator + "
      "collisions); one dict per frame with the state, the desired state and the diagnostics. "
      "impulses: [{'frame', 'segment', 'point' (segment frame), 'impulse' (N·s, world)}].");
}

}  // namespace kinedyn::bind
