#include "robots/differential_drive.h"
#include "robots/paper_mobile_3r.h"
#include "robots/robot_model.h"

#include <stdexcept>
#include <string>

namespace geo {

const RobotRegistry& robot_registry() {
  static const RobotRegistry registry("robot model",
                                      {
                                          {"paper_mobile_3r",
                                           "the paper's 3R arm on a fixed platform, eq (17); "
                                           "params d, h, l2, l3, x, y, z, phi, lower, upper",
                                           &PaperMobile3r::from_params},
                                          {"differential_drive",
                                           "the paper's differential-drive platform, eq (14): "
                                           "q = (θr, θl) to the platform point (X, Y); params r, b",
                                           &DifferentialDrive::from_params},
                                      });
  return registry;
}

}  // namespace geo
