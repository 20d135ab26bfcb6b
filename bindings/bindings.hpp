#pragma once
// The pybind11 module kinedyn._core: one bind_* function per core area, each in its own file.
#include <pybind11/pybind11.h>

namespace kinedyn::bind {
void bind_model(pybind11::module_& m);
void bind_kinematics(pybind11::module_& m);
void bind_dynamics(pybind11::module_& m);
void bind_motion(pybind11::module_& m);
void bind_cloth(pybind11::module_& m);
void bind_sim(pybind11::module_& m);
void bind_world(pybind11::module_& m);
void bind_synth(pybind11::module_& m);
void bind_reaction(pybind11::module_& m);
}  // namespace kinedyn::bind
