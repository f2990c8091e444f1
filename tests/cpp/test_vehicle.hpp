// A small torpedo registered as a plant model, the way a new vehicle joins the project: its
// model (a template over the scalar type, so DualPlant gives the exact Jacobian and the tangent
// passes), its descriptor with the tuned PID and SMC gains and the rigid-body data, and one
// registration, all in test_vehicle.cpp. Nothing else in the core knows it.
//
// States [u v w p q r x y z phi theta psi] (body velocities, NED position, Euler angles), inputs
// [delta_r delta_s n]: decoupled first-order sway, heave and roll, a yaw rate on the rudder
// (Nomoto T = 1 s, K = 0.2 u^2), a pitch rate on the stern plane (a positive plane pitches the
// nose down) with a restoring moment, a surge speed on the propeller (1000 rpm hold 1.5 m/s),
// and the 6-DOF kinematics.
#pragma once

namespace qsscontrol::testing {

inline constexpr const char* kTestVehicle = "test_torpedo";

// Registers the vehicle once (later calls do nothing).
void register_test_vehicle();

}  // namespace qsscontrol::testing
