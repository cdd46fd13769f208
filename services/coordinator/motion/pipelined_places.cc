#include "services/coordinator/motion/pipelined_places.h"

namespace exs2d::coordinator {

std::vector<PickPlaceAction> PredictPipelinedPlaces(const std::vector<PickPlaceAction>& actions,
                                                    const std::set<std::string>& ready) {
  std::vector<PickPlaceAction> out;
  for (const PickPlaceAction& action : actions) {
    if (ready.count(action.subtask_id) > 0) {
      out.push_back(action);
      continue;
    }
    const PickPlaceAction* producer = nullptr;
    for (const PickPlaceAction& other : actions) {
      if (other.subtask_id == action.subtask_id || action.place_target_id.empty()) continue;
      if (other.pick_object_id == action.place_target_id) {
        producer = &other;
        break;
      }
    }
    if (producer == nullptr) continue;
    PickPlaceAction predicted = action;
    predicted.place_position_m =
        producer->place_position_m + Eigen::Vector3d(0, 0, producer->held_size_m.z());
    predicted.place_yaw_rad = producer->place_yaw_rad;
    out.push_back(std::move(predicted));
  }
  return out;
}

}  // namespace exs2d::coordinator
