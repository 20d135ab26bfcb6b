#include "core/sim/collision_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <mutex>
#include <string>

#include "core/common/error.hpp"
#include "core/sim/collision_detection.hpp"
#include "core/sim/ground_contact.hpp"
#include "core/sim/ground_depenetration.hpp"
#include "core/sim/point_jacobian.hpp"

namespace kinedyn {

CollisionPipeline::CollisionPipeline(const CollisionSettings& settings) { set_settings(settings); }

void CollisionPipeline::set_settings(const CollisionSettings& settings) {
  settings.validate();
  settings_ = settings;
}

void CollisionPipeline::reserve(const Model& model, int figures, int contacts) {
  const int segments = model.segment_count(), nv = kRootDofs + model.dof_count();
  broad_.reserve(figures, 4 * figures);
  capsules_.reserve(static_cast<size_t>(figures) * segments);
  first_capsule_.reserve(figures + 1);
  boxes_.reserve(figures);
  contacts_.reserve(contacts);
  previous_keys_.reserve(contacts);
  current_keys_.reserve(contacts);
  rows_.reserve(contacts);
  velocities_.reserve(figures);
  involved_.reserve(figures);
  involved_list_.reserve(figures);
  island_parent_.reserve(figures);
  island_id_.reserve(figures);
  island_start_.reserve(figures + 1);
  island_contacts_.reserve(contacts);
  correction_figures_.reserve(figures);
  translation_.reserve(figures);
  tipping_.reserve(figures);
  if (figure_impulse_.size() < nv) figure_impulse_.resize(nv);
  contact_start_.reserve(figures + 1);
  contact_index_.reserve(2 * static_cast<size_t>(contacts));
  fill_cursor_.reserve(figures + 1);
  pair_touching_.reserve(4 * static_cast<size_t>(figures));
  correction_ws_.moves.reserve(figures);
  correction_ws_.apart_at.reserve(4 * static_cast<size_t>(figures));
  // The rows and velocities themselves, at this model's size (their matrices keep it).
  if (static_cast<int>(rows_.size()) < contacts) rows_.resize(contacts);
  for (ContactRow& r : rows_) {
    for (auto* m : {&r.Jt_a, &r.K_a, &r.Jt_b, &r.K_b})
      if (m->rows() < nv) m->resize(nv, 3);
  }
  if (static_cast<int>(velocities_.size()) < figures) velocities_.resize(figures);
  for (Eigen::VectorXd& v : velocities_)
    if (v.size() < nv) v.resize(nv);
  inverse_inertia_for(model);
}

std::span<const WorldCapsule> CollisionPipeline::capsules(int figure) const {
  return std::span<const WorldCapsule>(capsules_).subspan(
      first_capsule_[figure], first_capsule_[figure + 1] - first_capsule_[figure]);
}

namespace {

void check_figure(const CollisionFigure& f, size_t i) {
  const std::string where = "collision figure " + std::to_string(i);
  if (!f.model || !f.state || !f.kinematics)
    throw Error(where + ": model, state and kinematics must all be given");
  const Model& m = *f.model;
  if (static_cast<int>(f.kinematics->origin.size()) != m.segment_count() ||
      f.state->qd.size() != m.dof_count())
    throw Error(where + ": state or kinematics do not fit model '" + m.name + "'");
  if (!is_finite(f.state->root_position))
    throw Error(where + ": state.root_position has NaN or Inf");
  const Vec3 d = f.kinematics->origin[0] - f.state->root_position;
  if (!(glm::length(d) <= 1e-9 * (1.0 + glm::length(f.state->root_position))))
    throw Error(where + ": kinematics are not those of the state (pelvis " +
                std::to_string(glm::length(d)) + " m apart): run forward_kinematics first");
  check_support(m, f.support);
}

}  // namespace

void CollisionPipeline::detect(std::span<const CollisionFigure> figures, ParallelRunner* runner) {
  const int nf = static_cast<int>(figures.size());
  // Checked first (the message is built only on failure).
  for (int i = 0; i < nf; ++i) {
    const CollisionFigure& f = figures[i];
    if (!f.model || !f.state || !f.kinematics ||
        static_cast<int>(f.kinematics->origin.size()) != f.model->segment_count() ||
        !(glm::length(f.kinematics->origin[0] - f.state->root_position) <=
          1e-9 * (1.0 + glm::length(f.state->root_position))) ||
        f.state->qd.size() != f.model->dof_count() || f.support.count < 0 ||
        f.support.count > SupportingSegments::kMax)
      check_figure(f, i);
    for (int k = 0; k < f.support.count; ++k)
      if (f.support.segment[k] < 0 || f.support.segment[k] >= f.model->segment_count())
        check_figure(f, i);
  }
  // 1. Shapes.
  first_capsule_.resize(nf + 1);
  first_capsule_[0] = 0;
  for (int i = 0; i < nf; ++i)
    first_capsule_[i + 1] = first_capsule_[i] + figures[i].model->segment_count();
  capsules_.resize(first_capsule_[nf]);
  boxes_.resize(nf);
  const double margin = settings_.contact_margin;
  for_each_index(runner, nf, [&](int i) {
    const std::span<WorldCapsule> caps(capsules_.data() + first_capsule_[i],
                                       first_capsule_[i + 1] - first_capsule_[i]);
    pose_capsules(*figures[i].model, *figures[i].kinematics, caps);
    // Half the margin on each box: boxes overlap when their gap is under the margin.
    boxes_[i] = capsules_bounds(caps, 0.5 * margin);
  });
  // 2. Broad phase.
  pairs_ = broad_.find_pairs(boxes_);
  // 3. Narrow phase: figure pairs, then the floor.
  contacts_.clear();
  pair_touching_.resize(pairs_.size());
  for (size_t k = 0; k < pairs_.size(); ++k) {
    const FigurePair& p = pairs_[k];
    const Vec3 hint = figures[p.a].state->root_position - figures[p.b].state->root_position;
    pair_touching_[k] =
        find_figure_contacts(p.a, capsules(p.a), p.b, capsules(p.b), margin, hint, contacts_) > 0;
  }
  for (int i = 0; i < nf; ++i)
    if (boxes_[i].min.y < margin)
      find_ground_contacts(i, capsules(i), figures[i].support, margin, contacts_);
  // Persisting: the same contact was there at the previous step (previous_keys_ is sorted).
  for (Contact& c : contacts_)
    c.persisting = std::binary_search(previous_keys_.begin(), previous_keys_.end(), c.key());
}

std::span<const int> CollisionPipeline::contact_indices(int figure) const {
  if (figure < 0 || figure + 1 >= static_cast<int>(contact_start_.size())) return {};
  return std::span<const int>(contact_index_)
      .subspan(contact_start_[figure], contact_start_[figure + 1] - contact_start_[figure]);
}

int CollisionPipeline::append_reaction_forces(int figure, double dt,
                                              std::vector<ExternalForce>& out) const {
  if (!is_finite(dt) || !(dt > 0.0))
    throw Error("reaction forces: dt is " + std::to_string(dt) + ", must be finite and > 0");
  int added = 0;
  for (int k : contact_indices(figure))
    added += kinedyn::append_reaction_forces(std::span<const Contact>(&contacts_[k], 1), figure, dt,
                                             out);
  return added;
}

InverseInertia& CollisionPipeline::inverse_inertia_for(const Model& model) {
  for (auto& w : inertias_)
    if (w->model == &model) return *w;
  inertias_.push_back(std::make_unique<InverseInertia>(model));
  return *inertias_.back();
}

void CollisionPipeline::build_rows(std::span<const CollisionFigure> figures,
                                   ParallelRunner* runner) {
  const int nf = static_cast<int>(figures.size());
  const int nc = static_cast<int>(contacts_.size());
  // Contacts of each figure (counting sort, figure order then contact order).
  contact_start_.assign(nf + 1, 0);
  for (const Contact& c : contacts_) {
    ++contact_start_[c.figure_a + 1];
    if (c.figure_b != kGround) ++contact_start_[c.figure_b + 1];
  }
  for (int i = 0; i < nf; ++i) contact_start_[i + 1] += contact_start_[i];
  contact_index_.resize(contact_start_[nf]);
  fill_cursor_.assign(contact_start_.begin(), contact_start_.end() - 1);
  for (int k = 0; k < nc; ++k) {
    contact_index_[fill_cursor_[contacts_[k].figure_a]++] = k;
    if (contacts_[k].figure_b != kGround) contact_index_[fill_cursor_[contacts_[k].figure_b]++] = k;
  }
  if (static_cast<int>(rows_.size()) < nc) rows_.resize(nc);
  if (static_cast<int>(velocities_.size()) < nf) velocities_.resize(nf);
  involved_.assign(nf, 0);
  involved_list_.clear();
  for (int k = 0; k < nc; ++k) {
    ContactRow& r = rows_[k];
    const Contact& c = contacts_[k];
    r.velocity_a = c.figure_a;
    r.velocity_b = c.figure_b;  // kGround is -1: the solver's immovable body
    const bool ground = c.figure_b == kGround;
    r.restitution = ground ? settings_.ground_restitution : settings_.restitution;
    r.friction = ground ? settings_.ground_friction : settings_.friction;
  }
  bool own_inertias = true;
  for (int i = 0; i < nf; ++i) {
    if (contact_start_[i] == contact_start_[i + 1]) continue;
    involved_[i] = 1;
    involved_list_.push_back(i);
    own_inertias = own_inertias && figures[i].inertia != nullptr;
    const Model& m = *figures[i].model;
    if (!figures[i].inertia) inverse_inertia_for(m);  // created here, not on the runner's threads
    velocities_[i].resize(kRootDofs + m.dof_count());
  }
  // Each figure's rows are its own (its side of each contact's Jᵀ and K, its velocity): the
  // figures are independent once each has its own inverse inertia workspace.
  const int ni = static_cast<int>(involved_list_.size());
  // An error (kinedyn::Error from a state the checks let through) leaves the runner's thread
  // through its body only here, and is thrown again on the caller's.
  std::exception_ptr error;
  std::mutex error_mutex;
  auto one = [&](int u) {
    const int i = involved_list_[u];
    const CollisionFigure& f = figures[i];
    try {
      build_figure_rows(figures, i, f.inertia ? *f.inertia : inverse_inertia_for(*f.model));
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  };
  for_each_index(own_inertias ? runner : nullptr, ni, one);
  if (error) std::rethrow_exception(error);
}

void CollisionPipeline::build_figure_rows(std::span<const CollisionFigure> figures, int i,
                                          InverseInertia& inv) {
  const CollisionFigure& f = figures[i];
  const Model& m = *f.model;
  const int nv = kRootDofs + m.dof_count();
  generalized_velocity(*f.state, velocities_[i]);
  const Bracing brace = bracing(figures, i);
  const bool ok =
      f.inertia_has_mass_matrix && &inv == f.inertia && f.support.count == 0
          ? prepare_inverse_inertia_given_mass_matrix(m, *f.kinematics, f.support, inv, brace)
          : prepare_inverse_inertia(m, *f.state, f.loads, f.support, inv, brace);
  for (int u = contact_start_[i]; u < contact_start_[i + 1]; ++u) {
    const int k = contact_index_[u];
    const Contact& c = contacts_[k];
    ContactRow& r = rows_[k];
    const bool side_a = c.figure_a == i;
    auto& Jt = side_a ? r.Jt_a : r.Jt_b;
    auto& K = side_a ? r.K_a : r.K_b;
    Jt.resize(nv, 3);
    K.resize(nv, 3);
    inv.jacobian.resize(3, nv);
    // The figure's own kinematics: those prepare_inverse_inertia computed are the same (FK of
    // the same state), and a given mass matrix comes without any.
    point_jacobian(m, *f.kinematics, side_a ? c.segment_a : c.segment_b, c.point, inv.jacobian);
    Jt = inv.jacobian.transpose();
    if (ok) {
      apply_inverse_inertia(inv, Jt, K);
    } else {
      K.setZero();  // cannot be factorized (never for a valid model): the figure does not move
    }
  }
}

int CollisionPipeline::island_of(int figure) {
  int r = figure;
  while (island_parent_[r] != r) r = island_parent_[r];
  while (island_parent_[figure] != r) {
    const int next = island_parent_[figure];
    island_parent_[figure] = r;
    figure = next;
  }
  return r;
}

void CollisionPipeline::solve(ParallelRunner* runner) {
  const int nf = static_cast<int>(involved_.size());
  const int nc = static_cast<int>(contacts_.size());
  const std::span<Contact> contacts(contacts_);
  const std::span<ContactRow> rows(rows_.data(), nc);
  const std::span<Eigen::VectorXd> velocities(velocities_.data(), nf);
  if (!runner) {
    solve_contacts(contacts, rows, velocities, settings_.iterations);
    return;
  }
  // Islands: figures joined by contacts between them (the ground joins nothing: it does not
  // move).  Each island's contacts in contact order, islands in the order of their first
  // contact.
  island_parent_.resize(nf);
  for (int i : involved_list_) island_parent_[i] = i;
  for (const Contact& c : contacts_)
    if (c.figure_b != kGround) {
      const int a = island_of(c.figure_a), b = island_of(c.figure_b);
      if (a != b) island_parent_[std::max(a, b)] = std::min(a, b);
    }
  island_id_.assign(nf, -1);
  island_start_.clear();
  for (const Contact& c : contacts_) {
    const int root = island_of(c.figure_a);
    if (island_id_[root] < 0) {
      island_id_[root] = static_cast<int>(island_start_.size());
      island_start_.push_back(0);
    }
    ++island_start_[island_id_[root]];
  }
  const int islands = static_cast<int>(island_start_.size());
  island_start_.push_back(0);
  for (int k = 0, sum = 0; k <= islands; ++k) {
    const int count = island_start_[k];
    island_start_[k] = sum;
    sum += count;
  }
  island_contacts_.resize(nc);
  fill_cursor_.assign(island_start_.begin(), island_start_.end() - 1);
  for (int k = 0; k < nc; ++k)
    island_contacts_[fill_cursor_[island_id_[island_of(contacts_[k].figure_a)]]++] = k;
  runner->parallel_for(islands, [&](int k) {
    solve_contact_set(contacts, rows, velocities, settings_.iterations,
                      std::span<const int>(island_contacts_)
                          .subspan(island_start_[k], island_start_[k + 1] - island_start_[k]));
  });
}

namespace {

// A segment of the trunk (pelvis, spine, neck, head): not part of an arm or a leg.
bool trunk_segment(const Model& m, int s) {
  for (int a = s; a >= 0; a = m.segments[a].parent)
    for (const Limb& l : m.limbs)
      if (a == l.segments[0]) return false;
  return true;
}

}  // namespace

Bracing CollisionPipeline::bracing(std::span<const CollisionFigure> figures, int i) const {
  // A figure struck on its trunk by another braces (its joints resist the impact,
  // prepare_inverse_inertia): the push moves the whole body, not the chest alone.  A figure
  // striking another's trunk with a limb braces that limb's chain (the muscle tension of a
  // punch or a kick): the fist hits with the arm and the trunk behind it, not with the hand
  // alone on free joints.  Its legs stay free: braced to the ground it would hit with the
  // whole body's mass.
  const Model& m = *figures[i].model;
  // A free figure on the floor braces against it (CollisionSettings::ground_joint_impedance).
  Bracing b;
  for (int u = contact_start_[i]; u < contact_start_[i + 1]; ++u) {
    const Contact& c = contacts_[contact_index_[u]];
    if (c.figure_b == kGround) {
      if (figures[i].support.count == 0 && figures[i].fallen)
        b.joints = std::max(b.joints, settings_.ground_joint_impedance);
      continue;
    }
    const bool side_a = c.figure_a == i;
    const int own = side_a ? c.segment_a : c.segment_b;
    const int other = side_a ? c.figure_b : c.figure_a;
    const int other_segment = side_a ? c.segment_b : c.segment_a;
    if (trunk_segment(m, own)) {
      b.joints = std::max(b.joints, settings_.impact.joint_impedance);
    } else if (b.chain_segment < 0 && trunk_segment(*figures[other].model, other_segment)) {
      b.chain = settings_.impact.strike_impedance;
      b.chain_segment = own;
    }
  }
  return b;
}

void CollisionPipeline::tip_struck_figures(std::span<const CollisionFigure> figures) {
  const int nf = static_cast<int>(figures.size());
  tipping_.assign(nf, TippingImpulse{});
  if (!settings_.impact.tipping) return;
  for (int i = 0; i < nf; ++i) {
    const CollisionFigure& f = figures[i];
    if (!involved_[i] || f.support.count == 0) continue;
    // Struck by another figure: the ground alone cannot tip a standing figure.
    bool struck = false;
    for (int u = contact_start_[i]; u < contact_start_[i + 1]; ++u)
      struck = struck || contacts_[contact_index_[u]].figure_b != kGround;
    if (!struck) continue;
    const Model& m = *f.model;
    if (figure_impulse_.size() != kRootDofs + m.dof_count())
      figure_impulse_.resize(kRootDofs + m.dof_count());
    figure_impulse_.setZero();
    for (int u = contact_start_[i]; u < contact_start_[i + 1]; ++u) {
      const int k = contact_index_[u];
      const ContactRow& r = rows_[k];
      if (contacts_[k].figure_a == i)
        figure_impulse_.noalias() += r.Jt_a * r.impulse;
      else
        figure_impulse_.noalias() -= r.Jt_b * r.impulse;
    }
    // The figure's own inverse inertia still holds its preparation (velocities, which the
    // response changed, are no input of it); the shared one of a model is prepared for this
    // figure again.
    InverseInertia& inv = f.inertia ? *f.inertia : inverse_inertia_for(m);
    if (!f.inertia &&
        !prepare_inverse_inertia(m, *f.state, f.loads, f.support, inv, bracing(figures, i)))
      continue;
    if (!inv.ready) continue;
    tipping_[i] = tip_from_impulse(m, *f.state, f.loads, figure_impulse_, settings_.impact, inv);
  }
}

void CollisionPipeline::depenetrate_free_figures(std::span<const CollisionFigure> figures,
                                                 ParallelRunner* runner) {
  bool own_inertias = true;
  for (int i : involved_list_) own_inertias = own_inertias && figures[i].inertia != nullptr;
  const int ni = static_cast<int>(involved_list_.size());
  auto one = [&](int u) {
    const int i = involved_list_[u];
    const CollisionFigure& f = figures[i];
    // A standing figure's feet hold it (collision_solver.hpp); see CollisionFigure::fallen.
    if (f.support.count > 0 || !f.fallen) return;
    // velocities_[i] is free: the state has taken its velocities.
    Eigen::VectorXd& dx = velocities_[i];
    if (!ground_depenetration(*f.model, *f.state, contacts_, rows_, contact_indices(i), i,
                              settings_.iterations, dx))
      return;
    if (!dx.allFinite()) return;
    const Model& m = *f.model;
    displace_state(m, dx, *f.state);
    // Its capsules where it now is, for the translation that follows (the figure's own
    // workspace, free until its next step; the shared one of its model when it has none).
    Kinematics& kin = f.inertia ? f.inertia->dynamics.kin : inverse_inertia_for(m).dynamics.kin;
    forward_kinematics(m, *f.state, kin);
    pose_capsules(m, kin,
                  std::span<WorldCapsule>(capsules_.data() + first_capsule_[i],
                                          first_capsule_[i + 1] - first_capsule_[i]));
  };
  for_each_index(own_inertias ? runner : nullptr, ni, one);
}

void CollisionPipeline::step(std::span<const CollisionFigure> figures, ParallelRunner* runner) {
  detect(figures, runner);
  const int nf = static_cast<int>(figures.size());
  // 4. Impulse response.
  build_rows(figures, runner);
  solve(runner);
  for (int i : involved_list_)
    if (velocities_[i].allFinite()) set_generalized_velocity(velocities_[i], *figures[i].state);
  tip_struck_figures(figures);
  // 5. Positional correction: a free figure is first taken out of the floor through its own
  // inverse inertia (ground_depenetration.hpp), then whole figures are translated apart and
  // off the floor (what is left of that, and figures against figures).
  depenetrate_free_figures(figures, runner);
  correction_figures_.resize(nf);
  for (int i = 0; i < nf; ++i) {
    const CollisionFigure& f = figures[i];
    CorrectionFigure& cf = correction_figures_[i];
    double mass = f.model->mass;
    if (f.loads)
      for (const Load& l : f.loads->loads) mass += l.mass;
    cf.capsules = capsules(i);
    cf.reference = f.state->root_position;
    cf.bounds = capsules_bounds(cf.capsules);
    cf.inverse_mass = 1.0 / mass;
    cf.support = f.support;
    cf.involved = involved_[i] != 0;
    cf.touches_ground = false;
  }
  for (const Contact& c : contacts_)
    if (c.figure_b == kGround) correction_figures_[c.figure_a].touches_ground = true;
  translation_.resize(nf);
  remaining_overlap_ = correct_positions(pairs_, pair_touching_, correction_figures_,
                                         settings_.position_passes, translation_, correction_ws_);
  for (int i = 0; i < nf; ++i) figures[i].state->root_position += translation_[i];
  // Keys for the next step's persistence test.
  current_keys_.clear();
  for (const Contact& c : contacts_) current_keys_.push_back(c.key());
  std::sort(current_keys_.begin(), current_keys_.end());
  std::swap(previous_keys_, current_keys_);
}

}  // namespace kinedyn
