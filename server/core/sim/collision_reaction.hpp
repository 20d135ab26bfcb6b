#pragma once
// Reaction forces while in contact (2.3.3: "If the figures remain in contact, a reaction force
// acts between them.  Reaction forces and other external forces are considered in the inverse
// dynamics component of the dynamic controller").
//
// Choice: for a contact that persists from one step to the next (Contact::persisting), the
// reaction force is the impulse the response needed at it over the step divided by the step,
// F = P / dt, at the contact point (impulse–momentum: the mean force the contact carried
// during the step).  On the first step of a contact the impulse is an impact, not a sustained
// force, and is left out: the impact has already changed the velocities, and dividing it by dt
// would report a force that does not persist.  A figure leaning on another, or lying on the
// floor, gets each step the force that kept it from sinking in.
//
// The force is for the controller's inverse dynamics (BodyLoads::forces, next step; the world
// puts a standing figure's there, World::add_reaction_forces): it enters
// the torques (eq. 2.8) and the ZMP, which judge the motion; it is not integrated a second time
// (the impulses already moved the figures), so nothing is counted twice.
#include <span>
#include <vector>

#include "core/dynamics/body_loads.hpp"
#include "core/sim/collision_contact.hpp"

namespace kinedyn {

/// Appends the reaction forces on `figure` of the persisting contacts in `contacts` that
/// carried an impulse (figure b of a contact gets −P / dt on segment_b).  dt must be finite and
/// > 0 (kinedyn::Error).  Returns the number appended.
int append_reaction_forces(std::span<const Contact> contacts, int figure, double dt,
                           std::vector<ExternalForce>& out);

}  // namespace kinedyn
