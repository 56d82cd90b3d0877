#include "robots/paper_mobile_3r.h"
#include "robots/robot_model.h"

namespace geo {

const RobotRegistry& robot_registry() {
  static const RobotRegistry registry(
      "robot model",
      {
          {"paper_mobile_3r",
           "the paper's 3R arm on a fixed platform, eq (17); params d, h, l2, l3, x, y, z, phi",
           &PaperMobile3r::from_params},
      });
  return registry;
}

}  // namespace geo
