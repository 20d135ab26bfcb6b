// The world in-process (server/core/world): the same World, character factory, command checks
// and action decision the server's requests use, ticked by the caller instead of the tick loop,
// with numpy arrays out.  Scenarios (kinedyn scenario fight) run through this.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <memory>

#include "bindings.hpp"
#include "convert.hpp"
#include "core/world/action_catalog.hpp"
#include "core/world/action_libraries.hpp"
#include "core/world/character_factory.hpp"
#include "core/world/character_step.hpp"
#include "core/world/character_synth.hpp"
#include "core/world/command_checks.hpp"
#include "core/world/model_library.hpp"
#include "core/world/world.hpp"

namespace py = pybind11;

namespace kinedyn::bind {

namespace {

using namespace kinedyn::world;

py::array_t<double> vec3_rows(const std::vector<Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t(3)});
  auto r = a.mutable_unchecked<2>();
  for (size_t i = 0; i < v.size(); ++i) r(i, 0) = v[i].x, r(i, 1) = v[i].y, r(i, 2) = v[i].z;
  return a;
}

Vec3 vec3_arg(const Eigen::Vector3d& v) { return Vec3(v[0], v[1], v[2]); }

Hand hand_arg(const std::string& hand) {
  if (hand == "right") return Hand::Right;
  if (hand == "left") return Hand::Left;
  throw Error("hand: '" + hand + "' is not one of right, left");
}

void check(const std::string& problem) {
  if (!problem.empty()) throw Error(problem);
}

/// Collects every tick's events until the caller takes them.
struct EventLog final : FrameListener {
  std::vector<CharacterEvent> events;
  void on_frame(const World& w) override {
    for (const auto& c : w.characters())
      events.insert(events.end(), c->events.begin(), c->events.end());
    events.insert(events.end(), w.world_events().begin(), w.world_events().end());
  }
};

struct PyWorld {
  std::string data_dir;
  ModelLibrary models;
  ActionCatalog actions;
  ActionLibraries libraries;
  CharacterFactory factory;
  std::map<CharacterId, std::shared_ptr<SynthSnapshotCell>> cells;
  std::unique_ptr<ThreadPool> pool;
  std::unique_ptr<World> world;
  EventLog log;
  CharacterId next_id = 1;
  std::map<CharacterId, std::shared_ptr<const Model>> spawned;  // queued or alive
  std::map<CharacterId, std::array<double, kHandCount>> loads;

  PyWorld(const std::string& dir, const WorldSettings& s, int threads)
      : data_dir(dir), models(dir), actions(dir), libraries(dir), factory(dir) {
    if (threads < 1) throw Error("threads: must be >= 1, got " + std::to_string(threads));
    check(check_world_settings(s));
    if (threads > 1) pool = std::make_unique<ThreadPool>(threads);
    world = std::make_unique<World>(1, "python", s, pool.get());
  }

  const Model& model_of(CharacterId id) const {
    auto it = spawned.find(id);
    if (it == spawned.end()) throw Error("character_id: no character " + std::to_string(id));
    return *it->second;
  }

  const Character& alive(CharacterId id) const {
    const Character* c = world->find(id);
    if (!c)
      throw Error("character_id: character " + std::to_string(id) +
                  (spawned.count(id) ? " has not appeared yet (tick first)" : " does not exist"));
    return *c;
  }

  Tick submit(Command cmd) {
    auto t = world->submit(std::move(cmd));
    if (!t) throw Error("commands per tick: the queue is full");
    return *t;
  }

  CharacterId spawn(const std::string& model_name, const Eigen::Vector3d& position, double heading,
                    const std::string& garment) {
    check(check_name("model", model_name));
    check(check_heading(heading));
    const Vec3 p = vec3_arg(position);
    check(check_spawn_position(p, world->settings().half_extent));
    if (static_cast<int>(spawned.size()) >= world->settings().max_characters)
      throw Error("characters per world: " + std::to_string(spawned.size()) + " of " +
                  std::to_string(world->settings().max_characters));
    auto model = models.get(model_name);
    if (!model) throw Error("model: no model '" + model_name + "'");
    SpawnResult r = build_character(factory, next_id, model, p, heading, garment);
    if (r.problem != SpawnProblem::None) throw Error(r.message);
    // The motion synthesizer starts in the still posture, as the server's Spawn does.
    const auto lib = libraries.for_model(model)->current();
    if (auto still = lib->find("still")) {
      r.character->synth = std::make_unique<CharacterSynth>(*model, still, lib->longest_action());
      publish_synth_snapshot(*r.character->synth, 0.0, 0, 0);
      cells[next_id] = r.character->synth->cell;
    }
    submit(SpawnCommand{std::move(r.character)});
    spawned[next_id] = model;
    loads[next_id] = {0.0, 0.0};
    return next_id++;
  }

  Tick despawn(CharacterId id) {
    model_of(id);
    const Tick t = submit(DespawnCommand{id});
    spawned.erase(id);
    loads.erase(id);
    return t;
  }

  py::dict request_action(CharacterId id, const std::string& action, const std::string& transition,
                          const std::string& timing) {
    model_of(id);
    check(check_name("action", action));
    ActionRequest req;
    req.action = action;
    if (transition == "blend")
      req.transition = Transition::Blend;
    else if (transition == "connect")
      req.transition = Transition::Connect;
    else
      throw Error("transition: '" + transition + "' is not one of blend, connect");
    if (timing == "after_current")
      req.timing = Timing::AfterCurrent;
    else if (timing == "immediate")
      req.timing = Timing::Immediate;
    else
      throw Error("timing: '" + timing + "' is not one of after_current, immediate");
    std::string problem;
    auto resolved = libraries.resolve(spawned.at(id), action, problem);
    if (!resolved)
      throw Error("action: no action '" + action + "'" + (problem.empty() ? "" : ": " + problem));
    py::dict out;
    out["start_tick"] = py::none();
    auto cell = cells.find(id);
    if (cell == cells.end()) {
      out["accepted"] = false;
      out["reason"] = "invalid_request: the character has no synthesizer";
      return out;
    }
    const ActionPrediction p = predict_action_request(
        cell->second->read(), *spawned.at(id), *resolved,
        req.transition == Transition::Connect ? synth::Transition::Connect
                                              : synth::Transition::Blend,
        req.timing == Timing::Immediate ? synth::Timing::Immediate : synth::Timing::AfterCurrent,
        world->next_tick(), world->settings().dt());
    out["accepted"] = p.accepted;
    out["reason"] = p.reason;
    if (p.accepted) {
      req.resolved = resolved;
      const Tick t = submit(ActionRequestCommand{id, req});
      cell->second->record_accepted(
          std::move(resolved),
          req.transition == Transition::Connect ? synth::Transition::Connect
                                                : synth::Transition::Blend,
          req.timing == Timing::Immediate ? synth::Timing::Immediate : synth::Timing::AfterCurrent);
      out["start_tick"] = std::max(p.start_tick, t);
    }
    return out;
  }

  int segment(CharacterId id, const std::string& name) {
    std::string e;
    const int s = check_segment(model_of(id), name, e);
    check(e);
    return s;
  }

  Tick apply_impulse(CharacterId id, const std::string& seg, const Eigen::Vector3d& impulse,
                     const Eigen::Vector3d& point) {
    const InputLimits lim;
    ImpulseCommand c;
    c.character = id;
    c.impulse.segment = segment(id, seg);
    c.impulse.point = vec3_arg(point);
    c.impulse.impulse = vec3_arg(impulse);
    check(check_point(c.impulse.point, lim));
    check(check_impulse(c.impulse.impulse, lim));
    return submit(c);
  }

  Tick apply_force(CharacterId id, const std::string& seg, const Eigen::Vector3d& force,
                   double duration, const Eigen::Vector3d& point) {
    const InputLimits lim;
    ForceCommand c;
    c.character = id;
    c.force.segment = segment(id, seg);
    c.force.point = vec3_arg(point);
    c.force.force = vec3_arg(force);
    c.force.duration = duration;
    check(check_point(c.force.point, lim));
    check(check_force(c.force.force, duration, lim));
    return submit(c);
  }

  Tick attach_load(CharacterId id, const std::string& hand, double mass) {
    model_of(id);
    const Hand h = hand_arg(hand);
    check(check_load_mass(mass, InputLimits{}));
    double& held = loads[id][static_cast<int>(h)];
    if (held > 0.0) throw Error("hand: " + hand + " already holds " + std::to_string(held) + " kg");
    const Tick t = submit(LoadCommand{id, h, mass});
    held = mass;
    return t;
  }

  double release_load(CharacterId id, const std::string& hand) {
    model_of(id);
    const Hand h = hand_arg(hand);
    double& held = loads[id][static_cast<int>(h)];
    if (!(held > 0.0)) throw Error("hand: " + hand + " holds no load");
    submit(LoadCommand{id, h, 0.0});
    const double m = held;
    held = 0.0;
    return m;
  }

  void tick(int n) {
    if (n < 0) throw Error("n: must be >= 0");
    py::gil_scoped_release release;
    for (int i = 0; i < n; ++i) world->tick(&log);
  }

  py::list events() {
    py::list out;
    for (const CharacterEvent& e : log.events) {
      py::dict d;
      d["kind"] = event_kind_name(e.kind);
      d["character_id"] = e.character;
      d["tick"] = e.tick;
      auto it = spawned.find(e.character);
      const Character* c = world->find(e.character);
      const Model* m = c ? c->model.get() : (it != spawned.end() ? it->second.get() : nullptr);
      d["segment"] = (m && e.segment >= 0 && e.segment < m->segment_count())
                         ? py::cast(m->segments[e.segment].name)
                         : py::none();
      d["hand"] = e.hand == 0 ? py::cast("right") : e.hand == 1 ? py::cast("left") : py::none();
      d["point"] = to_np(e.point);
      d["vector"] = to_np(e.vector);
      d["value"] = e.value;
      d["detail"] = e.detail ? e.detail : "";
      d["action"] = e.action ? py::cast(e.action->name) : py::none();
      out.append(d);
    }
    log.events.clear();
    return out;
  }
};

py::dict diagnostics(const Character& c) {
  const ControlDiagnostics& g = c.ws.diagnostics;
  const Placement& p = c.placement;
  py::dict d;
  d["regime"] = regime_name(c.sim.regime);
  d["fell"] = c.sim.fell;
  // The Tipping regime's rotation about the support edge (rad, rad/s about its first axis).
  d["tip_angle"] = c.sim.tip_angle;
  d["tip_rate"] = glm::dot(c.sim.tip_velocity, c.sim.tip_axis);
  d["supported"] = g.supported;
  d["balanced"] = g.balanced_output;
  d["zmp"] = to_np(p.point_to_world(Vec3(g.zmp.x, 0.0, g.zmp.y)));
  d["mmp"] = to_np(p.point_to_world(Vec3(g.mmp.x, 0.0, g.mmp.y)));
  const auto& poly = c.ws.dynamic.output_balance.polygon;
  std::vector<Vec3> v;
  for (int i = 0; i < (g.supported ? poly.count : 0); ++i)
    v.push_back(p.point_to_world(Vec3(poly.vertices[i].x, 0.0, poly.vertices[i].y)));
  d["support_polygon"] = vec3_rows(v);
  d["stress"] = Eigen::VectorXd(g.stress);
  d["torque"] = Eigen::VectorXd(g.torque);
  d["tau_max"] = Eigen::VectorXd(g.tau_max);
  d["tau_min"] = Eigen::VectorXd(g.tau_min);
  d["max_stress_ratio"] = g.max_stress_ratio;
  d["stressed_dofs"] = g.stressed_dofs;
  d["passive_control"] = g.passive;
  d["arms_control"] = g.arms.reason != ControlReason::None;
  d["back_control"] = g.back.reason != ControlReason::None;
  d["pelvis_control"] = g.pelvis.reason != ControlReason::None;
  d["center_of_mass"] = to_np(c.kinematics.body_com);
  d["motion_time"] = c.sim.motion_time;
  d["clip"] = c.synth && c.synth->state.current ? c.synth->state.current->name : c.clip->name;
  d["clip_finished"] = clip_finished(c);
  // Since the spawn, every tick a contact with another character acted (world.cpp).
  d["figure_contact_ticks"] = c.contacts.contact_ticks;
  d["figure_contact_impulse_ns"] = c.contacts.normal_impulse_sum;
  d["figure_contact_impulse"] = to_np(c.contacts.impulse_sum);
  return d;
}

/// The motion side of a character (3.4, 3.5): what it is asked to do and how the reaction
/// generator sees it, in world coordinates.
py::dict motion(const Character& c) {
  const Model& m = *c.model;
  const Placement& p = c.placement;
  py::dict d;
  const Clip& target = c.synth ? synth_target(c) : *c.clip;
  d["action"] = c.synth && c.synth->state.current ? c.synth->state.current->name : c.clip->name;
  d["motion_time"] = c.sim.motion_time;
  d["action_finished"] = clip_finished(c);
  d["falling"] = c.synth ? c.synth->state.falling : false;
  BodyState want = clip_state(m, target, std::min(c.sim.motion_time, target.t_total));
  BodyState world_want = want;
  state_to_world(p, want, world_want);
  d["desired"] = world_want;
  py::list supporting, anchors;
  for (int li = 0; li < kLimbCount; ++li) {
    const LimbAnchor& a = c.sim.tracking.anchors[li];
    supporting.append(a.active);
    anchors.append(to_np(p.point_to_world(a.position)));
  }
  d["limb_supporting"] =
      supporting;  // model.limbs order (right leg, left leg, right arm, left arm)
  d["limb_anchor"] = anchors;
  d["limb_names"] = [&] {
    py::list n;
    for (const Limb& l : m.limbs) n.append(m.segments[l.segments[2]].name);
    return n;
  }();
  const bool reacts = c.synth && c.reactions;
  d["root_speed"] =
      reacts ? c.reactions->last.decision.speed : glm::length(c.sim.body.root_linear_velocity);
  d["root_acceleration"] = reacts ? c.reactions->last.decision.acceleration : 0.0;
  d["reaction"] = reacts ? reaction_kind_name(c.reactions->state.active) : "none";
  return d;
}

}  // namespace

void bind_world(py::module_& m) {
  py::class_<PyWorld>(m, "World", "A world of characters stepped in-process, as the server does")
      .def(py::init([](double dt, int threads, const std::string& data_dir, int max_characters,
                       double half_extent, double struck_impedance, double strike_impedance,
                       bool reaction_forces) {
             WorldSettings s;
             if (!(dt > 0.0) || !is_finite(dt)) throw Error("dt: must be finite and > 0");
             s.tick_hz = 1.0 / dt;
             s.max_characters = max_characters;
             s.half_extent = half_extent;
             s.collision.impact.joint_impedance = struck_impedance;
             s.collision.impact.strike_impedance = strike_impedance;
             s.collision_reaction_forces = reaction_forces;
             std::string dir = data_dir;
             if (dir.empty())  // kinedyn.paths: $KINEDYN_DATA or the repository's data/
               dir = py::str(py::module_::import("kinedyn.paths").attr("DATA_DIR"));
             if (!std::filesystem::is_directory(dir))
               throw Error("data_dir: '" + dir + "' is not a directory");
             return std::make_unique<PyWorld>(dir, s, threads);
           }),
           py::arg("dt") = 1.0 / 30.0, py::arg("threads") = 1, py::arg("data_dir") = "",
           py::arg("max_characters") = 1000, py::arg("half_extent") = 64.0,
           py::arg("struck_impedance") = ImpactSupport{}.joint_impedance,
           py::arg("strike_impedance") = ImpactSupport{}.strike_impedance,
           py::arg("reaction_forces") = WorldSettings{}.collision_reaction_forces,
           "dt: the fixed step (s); threads: the pool stepping characters and garments in "
           "parallel (1: the calling thread only); data_dir: models/, actions/, clips/, garments/ "
           "(default $KINEDYN_DATA or the repository's data/); struck_impedance, "
           "strike_impedance: the collision stage's bracing of a figure struck on its trunk and "
           "of a striking limb's chain (collision_settings.hpp ImpactSupport); reaction_forces: "
           "persisting contacts' forces in standing figures' loads (2.3.3)")
      .def_property_readonly("dt", [](const PyWorld& w) { return w.world->settings().dt(); })
      .def_property_readonly("threads",
                             [](const PyWorld& w) { return w.pool ? w.pool->size() : 1; })
      .def_property_readonly(
          "tick_count", [](const PyWorld& w) { return w.world->frame_tick(); },
          "the last tick computed (0 before the first)")
      .def_property_readonly("time", [](const PyWorld& w) { return w.world->frame_time(); })
      .def_property_readonly("next_tick", [](const PyWorld& w) { return w.world->next_tick(); })
      .def("spawn", &PyWorld::spawn, py::arg("model") = "humanoid",
           py::arg("position") = Eigen::Vector3d(0, 0, 0), py::arg("heading") = 0.0,
           py::arg("garment") = "",
           "Queues a character (it appears at the next tick); returns its id")
      .def("despawn", &PyWorld::despawn, py::arg("character_id"))
      .def("request_action", &PyWorld::request_action, py::arg("character_id"), py::arg("action"),
           py::arg("transition") = "blend", py::arg("timing") = "after_current",
           "The synthesizer's decision: {accepted, reason, start_tick}; queued when accepted")
      .def("apply_impulse", &PyWorld::apply_impulse, py::arg("character_id"), py::arg("segment"),
           py::arg("impulse"), py::arg("point") = Eigen::Vector3d(0, 0, 0),
           "impulse N·s (world) at point (segment frame, m); returns the tick it is applied at")
      .def("apply_force", &PyWorld::apply_force, py::arg("character_id"), py::arg("segment"),
           py::arg("force"), py::arg("duration"), py::arg("point") = Eigen::Vector3d(0, 0, 0))
      .def("attach_load", &PyWorld::attach_load, py::arg("character_id"), py::arg("hand"),
           py::arg("mass"))
      .def("release_load", &PyWorld::release_load, py::arg("character_id"), py::arg("hand"),
           "returns the mass released (kg)")
      .def("tick", &PyWorld::tick, py::arg("n") = 1)
      .def("events", &PyWorld::events,
           "Events since the last call, in order: dicts of kind, character_id, tick, segment, "
           "hand, point, vector, value")
      .def_property_readonly("character_ids",
                             [](const PyWorld& w) {
                               std::vector<CharacterId> ids;
                               for (const auto& c : w.world->characters()) ids.push_back(c->id);
                               return ids;
                             })
      .def(
          "root_transform",
          [](const PyWorld& w, CharacterId id) {
            const Character& c = w.alive(id);
            return py::make_tuple(to_np(c.state.root_position),
                                  quat_to_np(c.state.root_orientation));
          },
          py::arg("character_id"), "(position (3,), orientation (w, x, y, z)), world")
      .def(
          "joint_rotations",
          [](const PyWorld& w, CharacterId id) {
            const Character& c = w.alive(id);
            py::array_t<double> a(
                {static_cast<py::ssize_t>(c.pose.rotation.size()), py::ssize_t(4)});
            auto r = a.mutable_unchecked<2>();
            for (size_t i = 0; i < c.pose.rotation.size(); ++i) {
              const Quat& q = c.pose.rotation[i];
              r(i, 0) = q.w, r(i, 1) = q.x, r(i, 2) = q.y, r(i, 3) = q.z;
            }
            return a;
          },
          py::arg("character_id"),
          "(segments, 4) w, x, y, z: row 0 the root's world orientation, row i its joint rotation "
          "relative to the parent (as frames carry them)")
      .def(
          "segment_positions",
          [](const PyWorld& w, CharacterId id) { return vec3_rows(w.alive(id).kinematics.origin); },
          py::arg("character_id"), "(segments, 3) world origins of the segments")
      .def(
          "segment_rotations",
          [](const PyWorld& w, CharacterId id) {
            const Character& c = w.alive(id);
            py::array_t<double> a({static_cast<py::ssize_t>(c.kinematics.rotation.size()),
                                   py::ssize_t(3), py::ssize_t(3)});
            auto r = a.mutable_unchecked<3>();
            for (size_t s = 0; s < c.kinematics.rotation.size(); ++s)
              for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) r(s, i, j) = at(c.kinematics.rotation[s], i, j);
            return a;
          },
          py::arg("character_id"), "(segments, 3, 3) world rotations of the segments")
      .def(
          "body_state", [](const PyWorld& w, CharacterId id) { return w.alive(id).state; },
          py::arg("character_id"), "a copy of the character's BodyState, world")
      .def(
          "model", [](const PyWorld& w, CharacterId id) { return w.model_of(id).name; },
          py::arg("character_id"))
      .def(
          "diagnostics", [](const PyWorld& w, CharacterId id) { return diagnostics(w.alive(id)); },
          py::arg("character_id"),
          "The last step's control: regime, fell, tip_angle, tip_rate, zmp, mmp, support_polygon "
          "(world), stress, "
          "torque, tau_max/min (per DOF), max_stress_ratio, which controls acted, clip, "
          "motion_time")
      .def(
          "motion", [](const PyWorld& w, CharacterId id) { return motion(w.alive(id)); },
          py::arg("character_id"),
          "The motion side (3.4, 3.5): action, motion_time, action_finished, falling, desired "
          "(the target motion's BodyState now, world), limb_supporting / limb_anchor / "
          "limb_names (per limb of the model), root_speed and root_acceleration (the reaction "
          "check's |ṗ|, |p̈|), reaction (the running reaction's kind)")
      .def(
          "cloth",
          [](const PyWorld& w, CharacterId id, const std::string& detail) {
            const Character& c = w.alive(id);
            if (!c.garment) return py::object(py::none());
            const ClothSimulation& s = *c.garment->cloth;
            py::dict d;
            d["garment"] = c.garment->name;
            if (detail == "coarse") {
              d["positions"] = vec3_rows(s.state.x);
              d["normals"] = vec3_rows(s.smoothing_workspace.average_normal);
              d["triangles"] = s.model->faces;
            } else if (detail == "tessellated") {
              d["positions"] = vec3_rows(s.surface.positions);
              d["normals"] = vec3_rows(s.surface.normals);
              d["triangles"] = s.surface.triangles;
              d["topology_version"] = s.surface.topology_version;
            } else {
              throw Error("detail: '" + detail + "' is not one of coarse, tessellated");
            }
            d["frames"] = s.frames;
            return py::object(std::move(d));
          },
          py::arg("character_id"), py::arg("detail") = "tessellated",
          "The garment's mesh (world): {garment, positions, normals, triangles, frames}; None "
          "without a garment")
      .def_property_readonly("garment_count",
                             [](const PyWorld& w) { return w.world->garment_count(); })
      .def_property_readonly("stats", [](const PyWorld& w) {
        const TickTimeSummary s = w.world->stats().summary();
        py::dict d;
        d["ticks"] = s.ticks;
        d["p50_ms"] = s.p50_ms, d["p99_ms"] = s.p99_ms, d["max_ms"] = s.max_ms,
        d["mean_ms"] = s.mean_ms;
        return d;
      });
}

}  // namespace kinedyn::bind
