#pragma once
// Parameters of the reaction generator (dissertation 3.5).  The thresholds are the
// dissertation's (eqs. 3.6 and 3.9, "experimentally determined parameters"); kroot, kfoot and
// Trecovery have no published values (3.5.1: "an empirically determined parameter kroot";
// 3.5.3: Trecovery "is specified by the user"), so their defaults are ours and say why.
#include <string>

namespace kinedyn {

struct ReactionSettings {
  // Eq. 3.6, protective step: step_speed_min < |ṗ_root| < step_speed_max and
  // |p̈_root| > step_acceleration, with both feet on the ground.
  double step_speed_min = 0.5;      // m/s
  double step_speed_max = 1.0;      // m/s
  double step_acceleration = 10.0;  // m/s²
  // Eq. 3.9, falling down: |ṗ_root| > fall_speed and |p̈_root| > fall_acceleration.
  double fall_speed = 1.0;          // m/s
  double fall_acceleration = 10.0;  // m/s²
  // Eq. 3.7: p_root_term = kroot ṗ_root + p_root_init.  Not given in the dissertation; 0.3 s
  // moves the pelvis 15–30 cm for the speeds of eq. 3.6 (0.5–1 m/s), a human's step length.
  double k_root = 0.3;  // s
  // Eq. 3.8: p_flying_term = kfoot (p_root_term − p_base) + p_root_term.  1 puts the root
  // exactly midway between the feet, which is what 3.5.1 asks for ("the root segment is placed
  // middle between the base and the flying foot").
  double k_foot = 1.0;
  // 3.5.3: a recovery starts once some joint could not track its target (a non-zero stress of
  // eq. 2.9 for θ̈_tracking) for longer than this.  "Specified by the user": 0.5 s, fifteen
  // frames, long enough that a punch's momentary overload is left to dynamic control.
  double t_recovery = 0.5;  // s
  // The protective step's flying foot is lifted and set down over this time (its Tinit: the
  // step is handed to the synthesizer in BLEND mode with Tinit up to the landing, 3.5.1).
  // Not given in the dissertation; a quick human protective step takes about 0.3 s.
  double step_duration = 0.3;  // s
  // 3.5.2: the stand-up starts once the fallen figure has come to rest: its pelvis slower than
  // rest_speed and rest_rate and every joint slower than rest_joint_rate, or rest_timeout after
  // its fall's action ended (a figure that keeps twitching gets up anyway).  Ours: the speeds
  // of a body lying on the floor, and a second on the ground.
  double rest_speed = 0.2;       // m/s
  double rest_rate = 0.6;        // rad/s
  double rest_joint_rate = 2.0;  // rad/s
  double rest_timeout = 1.0;     // s
};

/// Throws kinedyn::Error naming the field unless every value is finite and in range
/// (thresholds >= 0, step_speed_min < step_speed_max, kroot >= 0, kfoot > 0, Trecovery > 0,
/// step_duration > 0,
/// rest speeds and rest_timeout > 0).
void validate(const ReactionSettings& settings);

}  // namespace kinedyn
