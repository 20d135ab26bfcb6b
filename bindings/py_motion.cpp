// Motion: BVH files (info, forward kinematics), clip import / retargeting, clip files,
// continuous sampling, constraints and extremum points.  numpy arrays out.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "core/motion/bvh.hpp"
#include "core/motion/clip.hpp"
#include "core/motion/clip_import.hpp"
#include "core/motion/clip_io.hpp"
#include "core/motion/unit_detection.hpp"

namespace py = pybind11;

namespace kinedyn::bind {

namespace {

py::array_t<double> rows3(const std::vector<Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t(3)});
  auto r = a.mutable_unchecked<2>();
  for (size_t i = 0; i < v.size(); ++i) r(i, 0) = v[i].x, r(i, 1) = v[i].y, r(i, 2) = v[i].z;
  return a;
}

py::dict unit_dict(const UnitChoice& u) {
  py::dict d;
  d["unit"] = u.unit;
  d["scale"] = u.scale;
  d["detected"] = u.detected;
  d["skeleton_height"] = u.skeleton_height;
  d["skeleton_height_m"] = u.skeleton_height * u.scale;
  return d;
}

py::dict sample_dict(const ClipSample& s) {
  py::dict d;
  d["root_position"] = to_np(s.root_position);
  d["root_linear_velocity"] = to_np(s.root_linear_velocity);
  d["root_linear_acceleration"] = to_np(s.root_linear_acceleration);
  d["root_orientation"] = quat_to_np(s.root_orientation);
  d["root_angular_velocity"] = to_np(s.root_angular_velocity);
  d["root_angular_acceleration"] = to_np(s.root_angular_acceleration);
  d["q"] = Eigen::VectorXd(s.q);
  d["qd"] = Eigen::VectorXd(s.qd);
  d["qdd"] = Eigen::VectorXd(s.qdd);
  return d;
}

ClipPart part_from(const std::string& name) {
  ClipPart p;
  if (!parse_clip_part(name, p))
    throw Error("unknown clip part '" + name +
                "' (root, right_foot, left_foot, right_hand, left_hand)");
  return p;
}

}  // namespace

void bind_motion(py::module_& m) {
  // ---- BVH ---------------------------------------------------------------------------------
  py::class_<BvhJoint>(m, "BvhJoint")
      .def_readonly("name", &BvhJoint::name)
      .def_readonly("parent", &BvhJoint::parent)
      .def_readonly("end_site", &BvhJoint::end_site)
      .def_readonly("line", &BvhJoint::line)
      .def_property_readonly("offset", [](const BvhJoint& j) { return to_np(j.offset); })
      .def_property_readonly("channels", [](const BvhJoint& j) {
        std::vector<std::string> out;
        for (BvhChannel c : j.channels) out.push_back(bvh_channel_name(c));
        return out;
      });

  py::class_<Bvh, std::shared_ptr<Bvh>>(m, "Bvh")
      .def_static(
          "load",
          [](const std::string& path) { return std::make_shared<Bvh>(load_bvh_file(path)); },
          py::arg("path"))
      .def_static(
          "parse",
          [](const std::string& text, const std::string& source) {
            return std::make_shared<Bvh>(parse_bvh(text, source));
          },
          py::arg("text"), py::arg("source") = "<string>")
      .def_readonly("source", &Bvh::source)
      .def_readonly("joints", &Bvh::joints)
      .def_readonly("channel_count", &Bvh::channel_count)
      .def_readonly("frame_count", &Bvh::frame_count)
      .def_readonly("frame_time", &Bvh::frame_time)
      .def_property_readonly("duration", &Bvh::duration)
      .def_property_readonly("motion", [](const Bvh& b) { return Eigen::MatrixXd(b.motion); })
      .def("find", &Bvh::find)
      .def(
          "rest_height", [](const Bvh& b) { return bvh_rest_height(b); },
          "Rest-pose vertical extent of the joints, file units")
      .def(
          "unit",
          [](const Bvh& b, double scale) {
            const double h = bvh_rest_height(b);
            return unit_dict(scale > 0 ? UnitChoice{"given", scale, false, h}
                                       : detect_unit(h, b.source));
          },
          py::arg("scale") = 0.0, "The unit: detected from the skeleton height, or the given scale")
      .def(
          "fk",
          [](const Bvh& b, int frame, double scale) {
            if (frame < 0 || frame >= b.frame_count)
              throw input_error(b.source, 0,
                                "frame " + std::to_string(frame) + " is out of range [0, " +
                                    std::to_string(b.frame_count) + ")");
            if (!(scale > 0) || !is_finite(scale)) throw Error("scale must be finite and > 0");
            std::vector<Vec3> p;
            std::vector<Mat3> r;
            bvh_forward_kinematics(b, frame, scale, p, r);
            py::array_t<double> rot(
                {static_cast<py::ssize_t>(r.size()), py::ssize_t(3), py::ssize_t(3)});
            auto w = rot.mutable_unchecked<3>();
            for (size_t i = 0; i < r.size(); ++i)
              for (int a = 0; a < 3; ++a)
                for (int c = 0; c < 3; ++c) w(i, a, c) = at(r[i], a, c);
            return py::make_tuple(rows3(p), rot);
          },
          py::arg("frame"), py::arg("scale"),
          "World joint positions (× scale, metres) and rotations of one frame, straight from the "
          "file");

  // ---- clips -------------------------------------------------------------------------------
  py::class_<Clip, std::shared_ptr<Clip>>(m, "Clip")
      .def_static(
          "load",
          [](const std::string& path) { return std::make_shared<Clip>(load_clip_file(path)); },
          py::arg("path"))
      .def_static(
          "parse",
          [](const std::string& text, const std::string& source) {
            return std::make_shared<Clip>(parse_clip_json(text, source));
          },
          py::arg("text"), py::arg("source") = "<string>")
      .def(
          "save", [](const Clip& c, const std::string& path) { save_clip_file(c, path); },
          py::arg("path"), "Write the clip file atomically")
      .def("to_json", &clip_to_json)
      .def_readonly("name", &Clip::name)
      .def_readonly("source", &Clip::source)
      .def_readwrite("model", &Clip::model)
      .def_readonly("loop", &Clip::loop)
      .def_readonly("dof_names", &Clip::dof_names)
      .def_readonly("frame_time", &Clip::frame_time)
      .def_readonly("frame_count", &Clip::frame_count)
      .def_readonly("t_total", &Clip::t_total)
      .def_readonly("t_init", &Clip::t_init)
      .def_readonly("t_term", &Clip::t_term)
      .def_readonly("import_report", &Clip::import_report)
      .def_property_readonly("root_position", [](const Clip& c) { return rows3(c.root_position); })
      .def_property_readonly(
          "root_orientation",
          [](const Clip& c) {
            py::array_t<double> a({static_cast<py::ssize_t>(c.frame_count), py::ssize_t(4)});
            auto r = a.mutable_unchecked<2>();
            for (int f = 0; f < c.frame_count; ++f) {
              const Quat& q = c.root_orientation[f];
              r(f, 0) = q.w, r(f, 1) = q.x, r(f, 2) = q.y, r(f, 3) = q.z;
            }
            return a;
          })
      .def_property_readonly("joint_angles",
                             [](const Clip& c) { return c.joint_angles.to_matrix(); })
      .def_property_readonly("dof_count", &Clip::dof_count)
      .def_property_readonly(
          "constraints",
          [](const Clip& c) {
            py::dict d;
            for (int p = 0; p < kClipPartCount; ++p) {
              py::list l;
              for (const auto& iv : c.constraints[p])
                l.append(py::make_tuple(iv.begin, iv.end, constraint_name(iv.kind)));
              d[clip_part_name(static_cast<ClipPart>(p))] = l;
            }
            return d;
          })
      .def_property_readonly(
          "extrema",
          [](const Clip& c) {
            std::vector<std::vector<double>> out;
            for (int k = 0; k < static_cast<int>(c.extremum_ranges.size()); ++k) {
              const auto e = c.extrema(k);
              out.emplace_back(e.begin(), e.end());
            }
            return out;
          },
          "Per coordinate (3 root position, 3 root rotation, then each DOF): extremum times")
      .def(
          "sample",
          [](const Clip& c, double t) {
            ClipSample s = ClipSample::for_clip(c);
            sample_clip(c, t, s);
            return sample_dict(s);
          },
          py::arg("t"), "Value, velocity and acceleration of every coordinate at time t")
      .def(
          "sample_many",
          [](const Clip& c, const Eigen::VectorXd& ts) {
            const auto n = ts.size();
            const int nd = c.dof_count();
            Eigen::MatrixXd pos(n, 3), vel(n, 3), acc(n, 3), ori(n, 4), w(n, 3), alpha(n, 3),
                q(n, nd), qd(n, nd), qdd(n, nd);
            ClipSample s = ClipSample::for_clip(c);
            for (Eigen::Index i = 0; i < n; ++i) {
              sample_clip(c, ts[i], s);
              for (int k = 0; k < 3; ++k) {
                pos(i, k) = s.root_position[k];
                vel(i, k) = s.root_linear_velocity[k];
                acc(i, k) = s.root_linear_acceleration[k];
                w(i, k) = s.root_angular_velocity[k];
                alpha(i, k) = s.root_angular_acceleration[k];
              }
              ori(i, 0) = s.root_orientation.w, ori(i, 1) = s.root_orientation.x;
              ori(i, 2) = s.root_orientation.y, ori(i, 3) = s.root_orientation.z;
              q.row(i) = s.q.transpose();
              qd.row(i) = s.qd.transpose();
              qdd.row(i) = s.qdd.transpose();
            }
            py::dict d;
            d["root_position"] = pos;
            d["root_linear_velocity"] = vel;
            d["root_linear_acceleration"] = acc;
            d["root_orientation"] = ori;
            d["root_angular_velocity"] = w;
            d["root_angular_acceleration"] = alpha;
            d["q"] = q;
            d["qd"] = qd;
            d["qdd"] = qdd;
            return d;
          },
          py::arg("times"), "sample() at many times, stacked into arrays")
      .def(
          "constraint_at",
          [](const Clip& c, const std::string& part, double t) {
            return std::string(constraint_name(constraint_at(c, part_from(part), t)));
          },
          py::arg("part"), py::arg("t"))
      .def("next_extremum", &next_extremum, py::arg("coordinate"), py::arg("t"));

  // ---- import ------------------------------------------------------------------------------
  py::class_<ImportOptions>(m, "ImportOptions")
      .def(py::init<>())
      .def_readwrite("map", &ImportOptions::map)
      .def_readwrite("scale", &ImportOptions::scale)
      .def_readwrite("skip_frames", &ImportOptions::skip_frames)
      .def_readwrite("fit_skeleton", &ImportOptions::fit_skeleton)
      .def_readwrite("model_path", &ImportOptions::model_path)
      .def_readwrite("character_path", &ImportOptions::character_path)
      .def_readwrite("frame_time", &ImportOptions::frame_time)
      .def_readwrite("t_init", &ImportOptions::t_init)
      .def_readwrite("t_term", &ImportOptions::t_term);

  m.def(
      "import_clip",
      [](const std::string& path, const ImportOptions& o) {
        ImportResult r = import_clip(path, o);
        py::dict d;
        d["clip"] = std::make_shared<Clip>(std::move(r.clip));
        d["fitted_model_json"] = r.fitted_model_json;
        d["model_name"] = r.model_name;
        return d;
      },
      py::arg("path"), py::arg("options") = ImportOptions{},
      "Import a BVH or DeepMimic motion file as a clip: {clip, fitted_model_json, model_name}; "
      "clip.import_report holds what was detected (JSON)");
  m.def("detect_motion_format", &detect_motion_format, py::arg("path"));
  m.def("write_file_atomically", &write_file_atomically, py::arg("path"), py::arg("text"));
}

}  // namespace kinedyn::bind
