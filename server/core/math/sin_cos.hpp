#pragma once
// The sines and cosines of a figure's joint angles, all at once.
//
// Forward kinematics turns every joint DOF by its angle, and the angles' sines and cosines
// were half of its cost as one libm sincos call per DOF (issue 2's FK <= 1 µs goal).  Here
// they are computed for an array of angles by one branch-free loop the compiler vectorises:
// Cody–Waite reduction by π/2 in three parts, then the Taylor series of sin and cos on
// [-π/4, π/4] (degrees 17 and 18: the truncation error, (π/4)^19 / 19! < 1e-19, is far below
// the last bit).  Within 2 ulp of libm's values (tests/cpp/test_sin_cos.cpp), except within
// ~1e-17 of a multiple of π/2, where the reduction's ~1e-33 absolute error is a few ulp.
// Angles beyond ±kSinCosReducedRange (where n·P2 would stop being exact) and non-finite ones
// take std::sin / std::cos, so NaN and Inf behave as there.
//
// The same kernel serves one angle and many, so the full and the partial FK passes give the
// same values bit for bit.

namespace kinedyn {

inline constexpr double kSinCosReducedRange = 1.0e5;

/// s[i] = sin(x[i]), c[i] = cos(x[i]) for i in [0, n).  x may not alias s or c.
void sin_cos_all(const double* x, int n, double* s, double* c);

}  // namespace kinedyn
