// usvs_consumer [CONFIG.yaml]: loads a usvs config (default: the installed egg simulation),
// and computes the five moment features of an ellipse, as another project linking usvs::usvs
// would. Exit 0 when the features are those of the ellipse, 1 when not, 2 on bad input.
#include <cmath>
#include <iostream>
#include <vector>

#include <Eigen/Core>

#include "usvs/Config.h"
#include "usvs/Error.h"
#include "usvs/Moments.h"
#include "usvs/Pose.h"

int main(int argc, char** argv) {
  try {
    const std::string path = argc > 1 ? argv[1] : USVS_CONSUMER_CONFIG;
    const usvs::Config config = usvs::loadConfig(path, {"servo.gain=0.1"});
    std::cout << "config " << path << ": servo.gain " << config.servo.gain << ", " << config.servo.rate_hz << " Hz\n";

    // Ellipse of semi-axes a = 10 mm, b = 5 mm, turned by α = 30°, centred at the pose's translation.
    const usvs::Pose centre = usvs::parsePose("2,30,0,0,0,0", "centre");
    const double a = 10e-3, b = 5e-3, alpha = M_PI / 6;
    std::vector<Eigen::Vector2d> polygon;
    for (int k = 0; k < 720; ++k) {
      const double t = 2 * M_PI * k / 720;
      const Eigen::Vector2d p(a * std::cos(t), b * std::sin(t));
      polygon.emplace_back(centre.t_m.x() + std::cos(alpha) * p.x() - std::sin(alpha) * p.y(),
                           centre.t_m.y() + std::sin(alpha) * p.x() + std::cos(alpha) * p.y());
    }
    const usvs::Features s = usvs::Features::of(usvs::Moments::ofPolygon(polygon));
    std::cout << "features: xg " << s.xg * 1e3 << " mm, yg " << s.yg * 1e3 << " mm, alpha " << s.alpha * 180 / M_PI
              << " deg, a " << s.a * 1e6 << " mm2, l1 " << s.l1 * 1e3 << " mm\n";
    // A 720-gon's moments are within 1e-4 (relative) of the ellipse's.
    const bool ok = std::abs(s.xg - 2e-3) < 1e-7 && std::abs(s.yg - 30e-3) < 1e-7 && std::abs(s.alpha - alpha) < 1e-4 &&
                    std::abs(s.a - M_PI * a * b) < 1e-4 * M_PI * a * b && std::abs(s.l1 - a) < 1e-4 * a;
    std::cout << (ok ? "usvs_consumer: ok\n" : "usvs_consumer: features differ from the ellipse's\n");
    return ok ? 0 : 1;
  } catch (const usvs::InputError& e) {
    std::cerr << "usvs_consumer: " << e.what() << "\n";
    return 2;
  }
}
