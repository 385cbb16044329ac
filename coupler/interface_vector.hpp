// The interface data of implicit coupling (docs/protocol.md, "Implicit coupling"): the vector the
// accelerators iterate on and the trial states sent to the fluid.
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

// The first trial end state of a step: 2 x (the structure's predicted mid-step state) - committed.
InterfaceState extrapolated_end(const InterfaceState& committed, const InterfaceState& predicted,
                                double time, int dimension);

// ||a - b||_2
double distance(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace ffsi::coupling
