#include "net/frame_encoder.hpp"

#include <algorithm>
#include <cstring>

#include "core/synth/action.hpp"
#include "net/cloth_encoding.hpp"
#include "net/pose_encoding.hpp"

namespace kinedyn::net {

using world::Character;
using world::CharacterEvent;

namespace {

void set_vec3(v1::Vec3* out, const Vec3& v) {
  out->set_x(v.x);
  out->set_y(v.y);
  out->set_z(v.z);
}

// Little-endian float32 (the wire's byte order; the server's hosts are little-endian).
void put_floats(std::string* out, const float* v, std::size_t n) {
  out->resize(n * sizeof(float));
  std::memcpy(out->data(), v, n * sizeof(float));
}

void put_vec3s(std::string* out, const std::vector<Vec3>& v, std::vector<float>& scratch) {
  scratch.resize(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) scratch[3 * i + k] = static_cast<float>(v[i][k]);
  put_floats(out, scratch.data(), scratch.size());
}

v1::Hand wire_hand(int hand) {
  if (hand == static_cast<int>(world::Hand::Right)) return v1::HAND_RIGHT;
  if (hand == static_cast<int>(world::Hand::Left)) return v1::HAND_LEFT;
  return v1::HAND_UNSPECIFIED;
}

}  // namespace

v1::EventKind wire_event_kind(world::EventKind kind) {
  using K = world::EventKind;
  switch (kind) {
    case K::Spawned:
      return v1::EVENT_KIND_SPAWNED;
    case K::Despawned:
      return v1::EVENT_KIND_DESPAWNED;
    case K::ImpulseReceived:
      return v1::EVENT_KIND_IMPULSE_RECEIVED;
    case K::ForceStarted:
      return v1::EVENT_KIND_FORCE_STARTED;
    case K::ForceEnded:
      return v1::EVENT_KIND_FORCE_ENDED;
    case K::LoadAttached:
      return v1::EVENT_KIND_LOAD_ATTACHED;
    case K::LoadReleased:
      return v1::EVENT_KIND_LOAD_RELEASED;
    case K::ActionRequested:
      return v1::EVENT_KIND_ACTION_REQUESTED;
    case K::ActionStarted:
      return v1::EVENT_KIND_ACTION_STARTED;
    case K::ActionEnded:
      return v1::EVENT_KIND_ACTION_ENDED;
    case K::ProtectiveStep:
      return v1::EVENT_KIND_PROTECTIVE_STEP;
    case K::Fall:
      return v1::EVENT_KIND_FALL;
    case K::Recovered:
      return v1::EVENT_KIND_RECOVERED;
    case K::Collision:
      return v1::EVENT_KIND_COLLISION;
    case K::ActionRejected:
      return v1::EVENT_KIND_ACTION_REJECTED;
    case K::ReactionStarted:
      return v1::EVENT_KIND_REACTION_STARTED;
    case K::Fell:
      return v1::EVENT_KIND_FELL;
  }
  return v1::EVENT_KIND_UNSPECIFIED;
}

FrameEncoder::FrameEncoder(SubscriptionKind kind) : kind_(std::move(kind)) {}

void FrameEncoder::append_pose(v1::PoseBlock* (v1::Frame::*add_block)(), const world::Character& c,
                               const Vec3& root, const Quat* rotation, double bound) {
  const bool quantized = kind_.encoding == v1::POSE_ENCODING_QUANTIZED;
  const Model* model = c.model.get();
  BlockCursor* cur = nullptr;
  for (auto& k : cursors_)
    if (k.model == model) cur = &k;
  if (!cur) {
    v1::PoseBlock* block = (frame_.*add_block)();
    block->set_model(model->name);
    block->set_segment_count(model->segment_count());
    block->set_encoding(kind_.encoding);
    if (quantized) block->set_position_bound(bound);
    cursors_.push_back({model, block, 0, false});
    cur = &cursors_.back();
  }
  cur->block->add_character_id_deltas(cur->any ? c.id - cur->last_id : c.id);
  cur->last_id = c.id;
  cur->any = true;
  const int segs = model->segment_count();
  const std::size_t rec = quantized ? quantized_pose_bytes(segs) : full_pose_bytes(segs);
  std::string* data = cur->block->mutable_data();
  const std::size_t at = data->size();
  data->resize(at + rec);
  auto* out = reinterpret_cast<unsigned char*>(data->data() + at);
  if (quantized)
    write_quantized_pose(root, rotation, segs, bound, out);
  else
    write_full_pose(root, rotation, segs, out);
}

void FrameEncoder::add_poses(const world::World& world) {
  if (kind_.encoding == v1::POSE_ENCODING_NONE) return;
  cursors_.clear();
  for (const Character* c : selected_)
    append_pose(&v1::Frame::add_poses, *c, c->state.root_position, c->pose.rotation.data(),
                world.settings().half_extent);
}

void FrameEncoder::add_events(const world::World& world) {
  auto add = [&](const CharacterEvent& e, const Model* model) {
    v1::Event* out = frame_.add_events();
    out->set_character_id(e.character);
    out->set_tick(e.tick);
    out->set_kind(wire_event_kind(e.kind));
    if (model && e.segment >= 0 && e.segment < model->segment_count())
      out->set_segment(model->segments[e.segment].name);
    out->set_hand(wire_hand(e.hand));
    if (e.point != Vec3(0.0)) set_vec3(out->mutable_point(), e.point);
    if (e.vector != Vec3(0.0)) set_vec3(out->mutable_vector(), e.vector);
    if (e.action) out->set_action(e.action->name);
    if (e.detail && *e.detail) out->set_detail(e.detail);
    out->set_value(e.value);
  };
  for (const Character* c : selected_)
    for (const CharacterEvent& e : c->events) add(e, c->model.get());
  for (const CharacterEvent& e : world.world_events())
    if (kind_.includes(e.character)) add(e, nullptr);
}

void FrameEncoder::add_diagnostics() {
  if (!kind_.diagnostics) return;
  for (const Character* c : selected_) {
    v1::CharacterDiagnostics* d = frame_.add_diagnostics();
    d->set_character_id(c->id);
    set_vec3(d->mutable_center_of_mass(), c->kinematics.body_com);
    d->set_right_hand_load(c->inputs.hand_load[static_cast<int>(world::Hand::Right)]);
    d->set_left_hand_load(c->inputs.hand_load[static_cast<int>(world::Hand::Left)]);
    d->set_active_forces(static_cast<std::uint32_t>(c->inputs.forces.size()));
    // The controller's diagnostics of the last step, in the clip's frame: placed in the world.
    const ControlDiagnostics& g = c->ws.diagnostics;
    const world::Placement& p = c->placement;
    const int n = c->model->dof_count();
    if (g.supported) {
      set_vec3(d->mutable_zmp(), p.point_to_world(Vec3(g.zmp.x, 0.0, g.zmp.y)));
      set_vec3(d->mutable_mmp(), p.point_to_world(Vec3(g.mmp.x, 0.0, g.mmp.y)));
      d->set_zmp_inside_support(g.balanced_output);
      const auto& poly = c->ws.dynamic.output_balance.polygon;
      floats_.resize(2 * static_cast<std::size_t>(poly.count));
      for (int i = 0; i < poly.count; ++i) {
        const Vec3 v = p.point_to_world(Vec3(poly.vertices[i].x, 0.0, poly.vertices[i].y));
        floats_[2 * i] = static_cast<float>(v.x);
        floats_[2 * i + 1] = static_cast<float>(v.z);
      }
      put_floats(d->mutable_support_polygon(), floats_.data(), floats_.size());
    }
    floats_.resize(n);
    for (int k = 0; k < n; ++k) floats_[k] = static_cast<float>(g.stress[k]);
    put_floats(d->mutable_joint_stress(), floats_.data(), n);
    for (int k = 0; k < n; ++k) floats_[k] = static_cast<float>(c->ws.acc.qdd[k]);
    put_floats(d->mutable_control_accelerations(), floats_.data(), n);
    for (int k = 0; k < n; ++k) {
      const double t = g.torque[k];
      const double avail = t >= 0 ? g.tau_max[k] : -g.tau_min[k];
      floats_[k] = static_cast<float>(avail > 0 ? std::abs(t) / avail : (t != 0 ? 1e9 : 0));
    }
    put_floats(d->mutable_stress_ratio(), floats_.data(), n);
    d->set_max_stress_ratio(g.max_stress_ratio);
    d->set_passive_control(g.passive);
    d->set_arms_control(g.arms.reason != ControlReason::None);
    d->set_back_control(g.back.reason != ControlReason::None);
    d->set_pelvis_control(g.pelvis.reason != ControlReason::None);
    d->set_regime(regime_name(c->sim.regime));
    d->set_fell(c->sim.fell);
  }
}

void FrameEncoder::add_garments(const world::World& world) {
  if (kind_.cloth == v1::CLOTH_DETAIL_NONE) return;
  const bool coarse = kind_.cloth == v1::CLOTH_DETAIL_COARSE;
  const auto hz = static_cast<world::Tick>(world.settings().tick_hz + 0.5);
  const bool periodic = hz > 0 && world.frame_tick() % hz == 0;
  for (const Character* c : selected_) {
    if (!c->garment) continue;
    const ClothSimulation& cloth = *c->garment->cloth;
    v1::GarmentFrame* g = frame_.add_garments();
    g->set_character_id(c->id);
    g->set_garment(c->garment->name);
    g->set_detail(kind_.cloth);
    // The coarse mesh never changes its triangles (version 1); the tessellated surface says.
    const std::uint64_t version = coarse ? 1 : cloth.surface.topology_version;
    g->set_topology_version(static_cast<std::uint32_t>(version));
    const std::vector<Vec3>& x = coarse ? cloth.state.x : cloth.surface.positions;
    const std::vector<Vec3>& nrm =
        coarse ? cloth.smoothing_workspace.average_normal : cloth.surface.normals;
    g->set_vertex_count(static_cast<std::uint32_t>(x.size()));
    if (kind_.cloth_encoding == v1::CLOTH_ENCODING_QUANTIZED) {
      g->set_encoding(v1::CLOTH_ENCODING_QUANTIZED);
      Vec3 lo, hi;
      bounding_box(x, lo, hi);
      set_vec3(g->mutable_box_min(), lo);
      set_vec3(g->mutable_box_max(), hi);
      std::string* qp = g->mutable_quantized_positions();
      qp->resize(6 * x.size());
      write_box_quantized(x, lo, hi, reinterpret_cast<unsigned char*>(qp->data()));
      std::string* qn = g->mutable_quantized_normals();
      qn->resize(2 * nrm.size());
      write_oct_normals(nrm, reinterpret_cast<unsigned char*>(qn->data()));
    } else {
      put_vec3s(g->mutable_positions(), x, floats_);
      put_vec3s(g->mutable_normals(), nrm, floats_);
    }
    auto it = std::lower_bound(topology_sent_.begin(), topology_sent_.end(), c->id,
                               [](const std::pair<world::CharacterId, std::uint64_t>& e,
                                  world::CharacterId id) { return e.first < id; });
    const bool known = it != topology_sent_.end() && it->first == c->id;
    if (!known || it->second != version || periodic) {
      std::string* out = g->mutable_indices();
      if (coarse) {
        const auto& faces = cloth.model->faces;
        out->resize(faces.size() * 3 * sizeof(std::uint32_t));
        auto* dst = reinterpret_cast<unsigned char*>(out->data());
        for (std::size_t f = 0; f < faces.size(); ++f)
          for (int k = 0; k < 3; ++k) {
            const auto v = static_cast<std::uint32_t>(faces[f][k]);
            std::memcpy(dst + (3 * f + k) * sizeof v, &v, sizeof v);
          }
      } else {
        const auto& tris = cloth.surface.triangles;
        out->resize(tris.size() * sizeof(tris[0]));
        std::memcpy(out->data(), tris.data(), out->size());
      }
      if (known)
        it->second = version;
      else
        topology_sent_.insert(it, {c->id, version});
    }
  }
}

void FrameEncoder::add_targets(const world::World& world) {
  if (!kind_.target || kind_.encoding == v1::POSE_ENCODING_NONE) return;
  cursors_.clear();
  for (const Character* c : selected_) {
    const Model* model = c->model.get();
    world::TargetPoseWorkspace* ws = nullptr;
    for (auto& w : target_ws_)
      if (w.first == model) ws = &w.second;
    if (!ws) ws = &target_ws_.emplace_back(model, world::TargetPoseWorkspace{}).second;
    Vec3 root;
    world::target_pose(*c, *ws, root, target_rotation_);
    append_pose(&v1::Frame::add_targets, *c, root, target_rotation_.data(),
                world.settings().half_extent);
  }
}

void FrameEncoder::encode(const world::World& world, std::string& out) {
  frame_.Clear();
  frame_.set_world_id(world.id());
  frame_.set_tick(world.frame_tick());
  frame_.set_time(world.frame_time());

  selected_.clear();
  if (kind_.characters.empty()) {
    for (const auto& c : world.characters()) selected_.push_back(c.get());
  } else {
    for (world::CharacterId id : kind_.characters)
      if (const Character* c = world.find(id)) selected_.push_back(c);
  }
  add_poses(world);
  add_events(world);
  add_diagnostics();
  add_garments(world);
  add_targets(world);
  frame_.SerializeToString(&out);
}

}  // namespace kinedyn::net
