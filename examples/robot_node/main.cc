// A minimal robot-side loop: load a controller file and run a few cycles on synthetic data.
// Usage: robot_node controller.yaml
#include <cstdio>
#include <exception>
#include <vector>

#include "phri/config/config_io.h"
#include "phri/control/controller.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s controller.yaml\n", argv[0]);
    return 2;
  }
  try {
    phri::Controller controller(phri::LoadConfigFile(argv[1]));
    const auto& config = controller.config();
    std::vector<double> scan(config.laser.num_beams, 5.0);
    phri::ControlOutput out;
    for (int k = 0; k < 50; ++k) {
      phri::SensorFrame frame;
      frame.stamp = k * config.sample_time;
      frame.f_push = 40.0;  // a steady 40 N push
      frame.ranges = scan;
      out = controller.Update(frame, frame.stamp);
    }
    std::printf("u_d=%.4f omega_d=%.4f status=%s\n", out.u_d, out.omega_d,
                phri::ToString(out.status));
    return out.status == phri::ControllerStatus::kOk && out.u_d > 0.0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "robot_node: %s\n", e.what());
    return 1;
  }
}
