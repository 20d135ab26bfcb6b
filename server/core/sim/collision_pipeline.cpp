#include "core/sim/collision_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/common/error.hpp"
#include "core/sim/collision_detection.hpp"
#include "core/sim/ground_contact.hpp"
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

void CollisionPipeline::detect(std::span<const CollisionFigure> figures) {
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
  for (int i = 0; i < nf; ++i) {
    const std::span<WorldCapsule> caps(capsules_.data() + first_capsule_[i],
                                       first_capsule_[i + 1] - first_capsule_[i]);
    pose_capsules(*figures[i].model, *figures[i].kinematics, caps);
    // Half the margin on each box: boxes overlap when their gap is under the margin.
    boxes_[i] = capsules_bounds(caps, 0.5 * margin);
  }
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

void CollisionPipeline::build_rows(std::span<const CollisionFigure> figures) {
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
  for (int k = 0; k < nc; ++k) {
    ContactRow& r = rows_[k];
    const Contact& c = contacts_[k];
    r.velocity_a = c.figure_a;
    r.velocity_b = c.figure_b;  // kGround is -1: the solver's immovable body
    const bool ground = c.figure_b == kGround;
    r.restitution = ground ? settings_.ground_restitution : settings_.restitution;
    r.friction = ground ? settings_.ground_friction : settings_.friction;
  }
  for (int i = 0; i < nf; ++i) {
    if (contact_start_[i] == contact_start_[i + 1]) continue;
    involved_[i] = 1;
    const CollisionFigure& f = figures[i];
    const Model& m = *f.model;
    InverseInertia& inv = inverse_inertia_for(m);
    const int nv = kRootDofs + m.dof_count();
    velocities_[i].resize(nv);
    generalized_velocity(*f.state, velocities_[i]);
    const bool ok =
        prepare_inverse_inertia(m, *f.state, f.loads, f.support, inv, bracing(figures, i));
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
      point_jacobian(m, inv.dynamics.kin, side_a ? c.segment_a : c.segment_b, c.point,
                     inv.jacobian);
      Jt = inv.jacobian.transpose();
      if (ok) {
        apply_inverse_inertia(inv, Jt, K);
      } else {
        K.setZero();  // cannot be factorized (never for a valid model): the figure does not move
      }
    }
  }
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

double CollisionPipeline::bracing(std::span<const CollisionFigure> figures, int i) const {
  // A figure struck on its trunk by another braces (its joints resist the impact,
  // prepare_inverse_inertia): the push moves the whole body, not the chest alone.  The
  // striking limb does not: braced to the ground it would hit with the whole body's mass
  // (a punch's effective mass is its arm's, a few kg).
  const Model& m = *figures[i].model;
  for (int u = contact_start_[i]; u < contact_start_[i + 1]; ++u) {
    const Contact& c = contacts_[contact_index_[u]];
    if (c.figure_b == kGround) continue;
    if (trunk_segment(m, c.figure_a == i ? c.segment_a : c.segment_b))
      return settings_.impact.joint_impedance;
  }
  return 0.0;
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
    // The inverse inertia is shared by the figures of a model: prepare it for this one again.
    InverseInertia& inv = inverse_inertia_for(m);
    if (!prepare_inverse_inertia(m, *f.state, f.loads, f.support, inv, bracing(figures, i)))
      continue;
    tipping_[i] = tip_from_impulse(m, *f.state, f.loads, figure_impulse_, settings_.impact, inv);
  }
}

void CollisionPipeline::step(std::span<const CollisionFigure> figures) {
  detect(figures);
  const int nf = static_cast<int>(figures.size());
  const int nc = static_cast<int>(contacts_.size());
  // 4. Impulse response.
  build_rows(figures);
  solve_contacts(contacts_, std::span<ContactRow>(rows_.data(), nc),
                 std::span<Eigen::VectorXd>(velocities_.data(), nf), settings_.iterations);
  for (int i = 0; i < nf; ++i)
    if (involved_[i] && velocities_[i].allFinite())
      set_generalized_velocity(velocities_[i], *figures[i].state);
  tip_struck_figures(figures);
  // 5. Positional correction.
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
