// Where a pipelined subtask puts its object. The orchestrator grounds every candidate on one observation, so
// a subtask that stacks on an object still being moved this round was grounded against that object where it
// stands now. Its place is predicted instead from the action that moves that object (the producer: the
// action whose pick_object_id is this action's place_target_id): the producer's place raised by the
// height of the producer's object (held_size_m.z()), at the producer's place yaw. A candidate without a
// producer among the actions cannot be planned this round and is dropped; ready actions are kept as grounded.
//
// Frames and units: world frame, meters, radians. Thread-safety: pure function. Status codes: none.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_PIPELINED_PLACES_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_PIPELINED_PLACES_H_

#include <set>
#include <string>
#include <vector>

#include "services/coordinator/motion/round_planner.h"

namespace exs2d::coordinator {

// `actions` in their order with every action not in `ready` either re-placed on its producer or dropped.
std::vector<PickPlaceAction> PredictPipelinedPlaces(const std::vector<PickPlaceAction>& actions,
                                                    const std::set<std::string>& ready);

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_PIPELINED_PLACES_H_
