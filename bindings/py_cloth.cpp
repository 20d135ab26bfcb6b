// Cloth (chapter 4): PN patch evaluation, garments (skirt, OBJ), and a garment simulated on a
// posed body, with numpy arrays in and out.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <memory>

#include "bindings.hpp"
#include "convert.hpp"
#include "core/action/keyframed_action.hpp"
#include "core/cloth/cloth_simulation.hpp"
#include "core/cloth/obj_import.hpp"
#include "core/cloth/skirt.hpp"
#include "core/kinematics/forward_kinematics.hpp"

namespace py = pybind11;

namespace kinedyn::bind {

namespace {

py::array_t<double> rows(const std::vector<Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t(3)});
  auto r = a.mutable_unchecked<2>();
  for (size_t i = 0; i < v.size(); ++i) r(i, 0) = v[i].x, r(i, 1) = v[i].y, r(i, 2) = v[i].z;
  return a;
}

/// A (k, 3) array of finite numbers, named in errors.
std::vector<Vec3> vec3_rows(const Eigen::MatrixXd& m, const std::string& name, int expected_rows) {
  if (m.cols() != 3 || (expected_rows >= 0 && m.rows() != expected_rows))
    throw Error(name + ": expected " + (expected_rows >= 0 ? std::to_string(expected_rows) : "k") +
                " rows of 3 numbers, got " + std::to_string(m.rows()) + " x " +
                std::to_string(m.cols()));
  std::vector<Vec3> out(m.rows());
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    out[i] = Vec3(m(i, 0), m(i, 1), m(i, 2));
    if (!is_finite(out[i])) throw Error(name + "[" + std::to_string(i) + "]: not finite");
  }
  return out;
}

/// Vlachos' patch at barycentric points (w = 1 - u - v on p[0], u on p[1], v on p[2]).
py::tuple pn_patch(const Eigen::MatrixXd& p, const Eigen::MatrixXd& n, const Eigen::MatrixXd& uv) {
  const std::vector<Vec3> pos = vec3_rows(p, "p", 3);
  std::vector<Vec3> nrm = vec3_rows(n, "n", 3);
  for (int k = 0; k < 3; ++k) {
    const double l = glm::length(nrm[k]);
    if (!(l > 1e-12)) throw Error("n[" + std::to_string(k) + "]: a normal must not be zero");
    nrm[k] /= l;  // PN triangles assume unit normals
  }
  if (uv.cols() != 2 && uv.size() > 0)
    throw Error("uv: expected rows of 2 numbers (u, v), got " + std::to_string(uv.cols()) +
                " columns");
  PnPatch patch;
  build_pn_patch(pos[0], pos[1], pos[2], nrm[0], nrm[1], nrm[2], patch);
  std::vector<Vec3> points(uv.rows()), normals(uv.rows());
  for (Eigen::Index i = 0; i < uv.rows(); ++i) {
    const double u = uv(i, 0), v = uv(i, 1);
    if (!is_finite(u) || !is_finite(v)) throw Error("uv[" + std::to_string(i) + "]: not finite");
    if (u < -1e-12 || v < -1e-12 || u + v > 1.0 + 1e-12)
      throw Error("uv[" + std::to_string(i) + "]: (" + std::to_string(u) + ", " +
                  std::to_string(v) + ") is outside the triangle (u >= 0, v >= 0, u + v <= 1)");
    const PnWeights w = pn_weights(u, v);
    points[i] = pn_point(patch, w);
    normals[i] = pn_normal(patch, w);
  }
  return py::make_tuple(rows(points), rows(normals));
}

/// A garment simulated on a body posed by BodyStates: forward kinematics of the body model
/// gives the capsules and segment poses each frame.
struct PyClothSim {
  std::shared_ptr<Model> body;
  Kinematics kin;
  ClothBodyFrame frame;
  std::unique_ptr<ClothSimulation> sim;

  PyClothSim(std::shared_ptr<ClothModel> cloth, std::shared_ptr<Model> body_model,
             const BodyState& state, const ClothStepSettings& st, const SmoothingSettings& sm,
             const TessellationOptions& tess)
      : body(std::move(body_model)), kin(*body) {
    pose(state);
    sim = std::make_unique<ClothSimulation>(std::move(cloth), st, sm, tess, frame);
  }

  void pose(const BodyState& s) {
    if (s.q.size() != body->dof_count())
      throw Error("state has " + std::to_string(s.q.size()) + " angles; the body model has " +
                  std::to_string(body->dof_count()) + " DOFs");
    if (!s.q.allFinite() || !is_finite(s.root_position)) throw Error("state has NaN or Inf");
    forward_kinematics(*body, s, kin);
    capture_body_frame(*body, kin, frame);
  }
};

ClothStepSettings step_settings(const std::string& integrator, int substeps) {
  ClothStepSettings st;
  if (!parse_integrator(integrator, st.integrator))
    throw Error("integrator: '" + integrator + "' is not one of euler, rk4");
  st.substeps = substeps;
  validate_step_settings(st, "cloth settings");
  return st;
}

SmoothingMode smoothing_mode(const std::string& name) {
  SmoothingMode m;
  if (!parse_smoothing_mode(name, m))
    throw Error("smoothing: '" + name + "' is not one of proposed, pn");
  return m;
}

}  // namespace

void bind_cloth(py::module_& m) {
  m.def("pn_patch", &pn_patch, py::arg("p"), py::arg("n"), py::arg("uv"),
        "PN triangle (Vlachos et al. 2001) of corners p (3x3) and normals n (3x3) at barycentric "
        "points uv (kx2; w = 1 - u - v on the first corner): (points kx3, unit normals kx3)");

  py::class_<ClothModel, std::shared_ptr<ClothModel>>(m, "ClothModel")
      .def_static(
          "skirt",
          [](const Model& body, const std::vector<int>& rings, const std::string& segment,
             double length) {
            SkirtOptions o;
            if (!rings.empty()) o.rings = rings;
            o.segment = segment;
            if (length > 0.0) o.length = length;
            return std::make_shared<ClothModel>(make_skirt(body, standing_body_frame(body), o));
          },
          py::arg("body"), py::arg("rings") = std::vector<int>{}, py::arg("segment") = "pelvis",
          py::arg("length") = 0.0,
          "The procedural skirt of 4.5 (default: 66 particles, 108 triangles, waist on the pelvis)")
      .def_static(
          "load_obj",
          [](const std::string& path, const Model& body) {
            return std::make_shared<ClothModel>(load_obj_garment(path, body));
          },
          py::arg("path"), py::arg("body"),
          "A garment from a Wavefront OBJ file with '#kinedyn pin SEGMENT V...' directives")
      .def_readonly("name", &ClothModel::name)
      .def_property_readonly("particle_count", &ClothModel::particle_count)
      .def_property_readonly("face_count", &ClothModel::face_count)
      .def_property_readonly("edge_count", &ClothModel::edge_count)
      .def_property_readonly("rest_positions",
                             [](const ClothModel& c) { return rows(c.rest_positions); })
      .def_property_readonly("faces", [](const ClothModel& c) { return c.faces; })
      .def_property_readonly("edges",
                             [](const ClothModel& c) {
                               std::vector<std::array<int, 2>> e;
                               for (const ClothEdge& x : c.edges) e.push_back(x.v);
                               return e;
                             })
      .def_property_readonly("rest_lengths",
                             [](const ClothModel& c) {
                               std::vector<double> l;
                               for (const ClothEdge& x : c.edges) l.push_back(x.rest_length);
                               return l;
                             })
      .def_readonly("masses", &ClothModel::mass)
      .def_property_readonly("attachments",
                             [](const ClothModel& c) {
                               py::list out;
                               for (const ClothAttachment& a : c.attachments)
                                 out.append(py::make_tuple(a.particle, a.segment, to_np(a.local)));
                               return out;
                             })
      .def_readonly("carrier_segment", &ClothModel::carrier_segment);

  py::class_<PyClothSim>(m, "ClothSim")
      .def(py::init([](std::shared_ptr<ClothModel> cloth, std::shared_ptr<Model> body,
                       const BodyState& state, const std::string& integrator, int substeps,
                       const std::string& smoothing, const std::string& tessellation, int level) {
             if (!cloth || !body) throw Error("ClothSim needs a cloth model and a body model");
             SmoothingSettings sm;
             sm.mode = smoothing_mode(smoothing);
             TessellationOptions tess;
             if (!parse_tessellation_scheme(tessellation, tess.scheme))
               throw Error("tessellation: '" + tessellation + "' is not one of fan18, grid");
             tess.level = level;
             return std::make_unique<PyClothSim>(std::move(cloth), std::move(body), state,
                                                 step_settings(integrator, substeps), sm, tess);
           }),
           py::arg("cloth"), py::arg("body"), py::arg("state"), py::arg("integrator") = "euler",
           py::arg("substeps") = 3, py::arg("smoothing") = "proposed",
           py::arg("tessellation") = "fan18", py::arg("level") = 2,
           "A garment at rest on a body in `state` (BodyState)")
      .def(
          "step",
          [](PyClothSim& s, const BodyState& state) {
            s.pose(state);
            advance_cloth(*s.sim, s.frame, /*timed=*/true);
          },
          py::arg("state"), "One 1/30 s frame: the body moves from its last pose to `state`")
      .def_property_readonly("frames", [](const PyClothSim& s) { return s.sim->frames; })
      .def_property_readonly("positions", [](const PyClothSim& s) { return rows(s.sim->state.x); })
      .def_property_readonly("velocities", [](const PyClothSim& s) { return rows(s.sim->state.v); })
      .def_property_readonly("surface_positions",
                             [](const PyClothSim& s) { return rows(s.sim->surface.positions); })
      .def_property_readonly("surface_normals",
                             [](const PyClothSim& s) { return rows(s.sim->surface.normals); })
      .def_property_readonly("triangles",
                             [](const PyClothSim& s) { return s.sim->surface.triangles; })
      .def_property_readonly("topology_version",
                             [](const PyClothSim& s) { return s.sim->surface.topology_version; })
      .def_property_readonly("triangles_per_face",
                             [](const PyClothSim& s) { return s.sim->layout.triangles_per_face; })
      .def_property(
          "smoothing",
          [](const PyClothSim& s) {
            return std::string(smoothing_mode_name(s.sim->smoothing.mode));
          },
          [](PyClothSim& s, const std::string& mode) {
            s.sim->smoothing.mode = smoothing_mode(mode);
            resmooth_cloth(*s.sim);
          })
      .def_property(
          "wind", [](const PyClothSim& s) { return to_np(s.sim->step.wind); },
          [](PyClothSim& s, const Eigen::Vector3d& w) { s.sim->step.wind = from_eigen(w); },
          "air velocity, m/s")
      .def(
          "surface",
          [](PyClothSim& s, const std::string& mode) {
            const SmoothingMode keep = s.sim->smoothing.mode;
            s.sim->smoothing.mode = smoothing_mode(mode);
            resmooth_cloth(*s.sim);
            py::tuple out =
                py::make_tuple(rows(s.sim->surface.positions), rows(s.sim->surface.normals));
            s.sim->smoothing.mode = keep;
            resmooth_cloth(*s.sim);
            return out;
          },
          py::arg("mode"),
          "(positions, normals) of the current frame smoothed in `mode` (proposed | pn)")
      .def_property_readonly(
          "average_normals",
          [](const PyClothSim& s) { return rows(s.sim->smoothing_workspace.average_normal); })
      .def_property_readonly(
          "controlled_normals",
          [](const PyClothSim& s) { return rows(s.sim->smoothing_workspace.controlled_normal); })
      .def_property_readonly(
          "edge_control",
          [](const PyClothSim& s) {
            const auto& ws = s.sim->smoothing_workspace;
            std::vector<Vec3> base, mid, normal;
            std::vector<double> h, curve, controlled, rest;
            std::vector<bool> shortened;
            for (int e = 0; e < s.sim->model->edge_count(); ++e) {
              const EdgeControl& c = ws.edge[e];
              base.push_back(c.base), mid.push_back(c.midpoint), normal.push_back(c.normal);
              h.push_back(c.h), curve.push_back(c.curve_length),
                  controlled.push_back(c.controlled_length);
              rest.push_back(s.sim->model->edges[e].rest_length), shortened.push_back(c.shortened);
            }
            py::dict d;
            d["base"] = rows(base), d["midpoint"] = rows(mid), d["normal"] = rows(normal);
            d["h"] = h, d["curve_length"] = curve, d["controlled_length"] = controlled;
            d["rest_length"] = rest, d["shortened"] = shortened;
            return d;
          },
          "Per coarse edge, the last proposed smoothing's edge length control (4.3.3)")
      .def(
          "controlled_length_error",
          [](const PyClothSim& s, int segments) {
            // Max |length - L| / L over the shortened (controlled) edges, the halves measured as
            // polylines of `segments` chords each (independent of the control's quadrature).
            const ClothModel& cm = *s.sim->model;
            const auto& ws = s.sim->smoothing_workspace;
            const auto& x = s.sim->state.x;
            double worst = 0.0;
            for (int e = 0; e < cm.edge_count(); ++e) {
              const EdgeControl& c = ws.edge[e];
              if (!c.shortened) continue;
              const ClothEdge& edge = cm.edges[e];
              const double len = polyline_controlled_length(
                  x[edge.v[0]], ws.controlled_normal[edge.v[0]], x[edge.v[1]],
                  ws.controlled_normal[edge.v[1]], c, segments);
              worst = std::max(worst, std::abs(len - edge.rest_length) / edge.rest_length);
            }
            return worst;
          },
          py::arg("segments") = 256)
      .def_property_readonly("last_timings",
                             [](const PyClothSim& s) {
                               const ClothStepReport& r = s.sim->last_step;
                               py::dict d;
                               d["integration_ms"] = 1e3 * r.integration_seconds;
                               d["collision_ms"] = 1e3 * r.collision_seconds;
                               d["smoothing_ms"] = 1e3 * s.sim->last_smoothing_seconds;
                               d["total_ms"] = 1e3 * (r.integration_seconds + r.collision_seconds +
                                                      s.sim->last_smoothing_seconds);
                               return d;
                             })
      .def_property_readonly("last_report",
                             [](const PyClothSim& s) {
                               const ClothStepReport& r = s.sim->last_step;
                               py::dict d;
                               d["max_penetration"] = r.max_penetration;
                               d["max_stretch"] = r.max_stretch;
                               d["stretch_corrections"] = r.stretch_corrections;
                               d["vertex_corrections"] = r.vertex_corrections;
                               d["face_corrections"] = r.face_corrections;
                               return d;
                             })
      .def_property_readonly(
          "stability_number",
          [](const PyClothSim& s) { return stability_number(*s.sim->model, s.sim->step); })
      .def_property_readonly(
          "capsules",
          [](const PyClothSim& s) {
            py::list out;
            for (const BodyCapsule& c : s.frame.capsules)
              out.append(py::make_tuple(to_np(c.p0), to_np(c.p1), c.radius, c.segment,
                                        s.sim->model->collides(c.segment)));
            return out;
          },
          "The body's capsules this frame: (p0, p1, radius, segment, collided)");

  // Keyframed actions baked into clips (the skirt scenario's squat), until the action
  // bindings have their own file.
  m.def(
      "load_action_clip",
      [](const std::string& path, const Model& model) {
        return std::make_shared<Clip>(load_keyframed_action(path, model));
      },
      py::arg("path"), py::arg("model"),
      "A keyframed action file (kinedyn-keyframes/1) baked into a clip");
}

}  // namespace kinedyn::bind
