#include "bindings.hpp"
#include "core/common/error.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "kinedyn simulation core (server/core) with numpy arrays in and out";
  pybind11::register_exception<kinedyn::Error>(m, "KinedynError", PyExc_ValueError);
  kinedyn::bind::bind_model(m);
  kinedyn::bind::bind_kinematics(m);
  kinedyn::bind::bind_dynamics(m);
  kinedyn::bind::bind_motion(m);
  kinedyn::bind::bind_cloth(m);
  kinedyn::bind::bind_sim(m);
  kinedyn::bind::bind_world(m);
  kinedyn::bind::bind_synth(m);
  kinedyn::bind::bind_reaction(m);
}
