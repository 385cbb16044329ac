// The interface data of implicit coupling (docs/protocol.md, "Implicit coupling"): the vector the
// accelerators iterate on, the trial states sent to the fluid, and the structure's averaged loads.
#pragma once

#include <string>
#include <vector>

#include "ffsi/coupling.pb.h"

namespace ffsi::coupling {

// z = [positions, dt x velocities] of a state: both parts are lengths of the order of the step's
// displacement, so one norm weighs them alike.
std::vector<double> interface_vector(const InterfaceState& s, double dt);

// The state of a vector z; normals are taken from `normals` (the accelerators move positions and
// velocities only; the structure's last normals belong to the nearest state it computed).
InterfaceState state_of(const std::vector<double>& z, double dt, const InterfaceState& normals,
                        double time, int dimension);

// The mid-step wall of a trial end state: positions and velocities averaged with the committed
// state (the trapezoidal rule's midpoint), normals the normalised mean.
InterfaceState midpoint(const InterfaceState& committed, const InterfaceState& end, double time,
                        int dimension);

// The first trial end state of a step: 2 x (the structure's predicted mid-step state) - committed.
InterfaceState extrapolated_end(const InterfaceState& committed, const InterfaceState& predicted,
                                double time, int dimension);

// The structure's loads of an implicit corrector: the trapezoidal mean of the loads at t^n (the
// predictor's) and at t^{n+1} (this iteration's).
InterfaceLoads trapezoidal_loads(const InterfaceLoads& at_start, const InterfaceLoads& at_end);

// ||a - b||_2
double distance(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace ffsi::coupling
