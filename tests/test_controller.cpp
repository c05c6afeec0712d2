// Controller: the control alone, fed frames by the test (the simulator's B-scans at poses the
// test chooses, or made-up images), its commands integrated by the test: saturation, latency,
// holding, loss, convergence, the watchdog on the frames' age, out-of-order frames.
#include <deque>

#include <gtest/gtest.h>

#include <visp3/core/vpExponentialMap.h>

#include "scenes.h"
#include "usvs/Controller.h"
#include "usvs/ServoLoop.h"

using namespace usvs;

namespace {

/** The egg scene, its model and a controller taught at probe.desired. */
struct Taught {
  Config config;
  test::Scene& scene;
  std::unique_ptr<SurfaceNormalModel> model;
  std::unique_ptr<Controller> controller;

  explicit Taught(const std::function<void(Config&)>& edit = {})
      : config(test::sceneOfConfig("egg_simulation.yaml").config), scene(test::sceneOfConfig("egg_simulation.yaml")) {
    if (edit) edit(config);
    model = makeNormalModel(config.model, scene.simulator->object());
    controller = std::make_unique<Controller>(config, *model);
    std::string why;
    BScan desired(config.image);  // noise-free: every controller of a test learns the same s*
    scene.simulator->slicer().slice(config.probe.desired.matrix(), desired);
    if (!controller->teach(desired, config.probe.desired.matrix(), &why)) ADD_FAILURE() << why;
  }
  /** Frame \p k at \p wMp, received and time-stamped k periods after the start. */
  Frame frame(int k, const vpHomogeneousMatrix& wMp) const {
    Frame f;
    f.wMp = wMp;
    f.image = scene.simulator->slicer().acquire(wMp);
    f.time_s = f.received_s = k / config.servo.rate_hz;
    return f;
  }
  /** Servos a simulated probe from probe.initial whose commands take effect \p latency frames
   *  late; returns the last step. */
  ControlStep closedLoop(int latency, int max_frames) {
    vpHomogeneousMatrix wMp = config.probe.initial.matrix();
    std::deque<Screw> pending(latency, Screw::Zero());
    ControlStep c;
    for (int k = 0; k < max_frames && controller->status() == RunStatus::running; ++k) {
      const Frame f = frame(k, wMp);
      c = controller->step(f, f.received_s);
      pending.push_back(c.v);
      const Screw v = pending.front();
      pending.pop_front();
      vpColVector screw(6);
      for (int i = 0; i < 6; ++i) screw[i] = v(i);
      wMp = wMp * vpExponentialMap::direct(screw, 1.0 / config.servo.rate_hz);
    }
    return c;
  }
};

}  // namespace

TEST(Controller, ShowingTheDesiredSectionConvergesAfterHoldFrames) {
  Taught t;
  const int hold = t.config.servo.convergence.hold_frames;
  for (int k = 0; k < hold; ++k) {
    const Frame f = t.frame(k, t.config.probe.desired.matrix());
    const ControlStep c = t.controller->step(f, f.received_s);
    ASSERT_TRUE(c.measured);
    EXPECT_EQ(c.iteration, k);
    EXPECT_EQ(c.status, k + 1 < hold ? RunStatus::running : RunStatus::converged) << k;
    EXPECT_LT(c.v.head<3>().norm(), 1e-4);  // at the desired pose the command is nearly nothing
  }
  const Frame after = t.frame(hold, t.config.probe.desired.matrix());
  EXPECT_EQ(t.controller->step(after, after.received_s).status, RunStatus::converged);  // stays stopped
}

TEST(Controller, ServoesFromTheInitialPoseAndConverges) {
  Taught t;
  const ControlStep c = t.closedLoop(0, 1000);
  EXPECT_EQ(c.status, RunStatus::converged) << c.message;
  EXPECT_LT(c.error.head<2>().cwiseAbs().maxCoeff(), t.config.servo.convergence.xg_m);
}

TEST(Controller, ConvergesWhenTheRobotExecutesCommandsTwoFramesLate) {
  Taught t;
  const ControlStep c = t.closedLoop(2, 1500);
  EXPECT_EQ(c.status, RunStatus::converged) << c.message;
}

TEST(Controller, SaturatesTheScrewToTheSpeedLimitsKeepingItsDirection) {
  Taught slow([](Config& c) {
    c.servo.max_linear_speed_m_s = 0.1e-3;
    c.servo.max_angular_speed_rad_s = 0.1 * M_PI / 180;
  });
  Taught free;
  const Frame f = slow.frame(0, slow.config.probe.initial.matrix());
  const ControlStep c = slow.controller->step(f, f.received_s);
  const ControlStep u = free.controller->step(f, f.received_s);
  ASSERT_TRUE(c.saturated);
  EXPECT_FALSE(u.saturated);
  EXPECT_LE(c.v.head<3>().norm(), 0.1e-3 * (1 + 1e-12));
  EXPECT_LE(c.v.tail<3>().norm(), 0.1 * M_PI / 180 * (1 + 1e-12));
  EXPECT_NEAR(c.v.normalized().dot(u.v.normalized()), 1.0, 1e-9);
}

TEST(Controller, HoldsBlackFramesWithZeroVelocityThenStops) {
  Taught t;
  const int held = t.config.servo.max_held_frames;
  Frame f = t.frame(0, t.config.probe.initial.matrix());
  f.image.pixels.setTo(0);
  for (int k = 0; k <= held; ++k) {
    f.time_s = f.received_s = k;
    const ControlStep c = t.controller->step(f, f.received_s);
    EXPECT_TRUE(c.frame_dropped);
    EXPECT_FALSE(c.measured);
    EXPECT_TRUE(c.v.isZero());
    EXPECT_EQ(c.status, k < held ? RunStatus::running : RunStatus::frames_dropped) << k;
  }
}

TEST(Controller, AFrozenFrameIsHeldAndTheNextNewFrameServoes) {
  Taught t;
  const Frame f = t.frame(0, t.config.probe.initial.matrix());
  EXPECT_FALSE(t.controller->step(f, f.received_s).v.isZero());
  Frame same = f;
  same.time_s = same.received_s = 1 / t.config.servo.rate_hz;  // the same pixels again, a noisy scanner: frozen
  const ControlStep c = t.controller->step(same, same.received_s);
  EXPECT_TRUE(c.frame_dropped);
  EXPECT_TRUE(c.v.isZero());
  EXPECT_EQ(c.status, RunStatus::running);
  const Frame next = t.frame(2, t.config.probe.initial.matrix());
  EXPECT_FALSE(t.controller->step(next, next.received_s).v.isZero());
}

TEST(Controller, AFrameIsFrozenOnlyWhenEveryPixelIsTheSame) {
  cv::Mat1b a(7, 5), view = cv::Mat1b(9, 6, uchar(3))(cv::Rect(1, 1, 5, 7));
  cv::randu(a, 0, 256);
  a.copyTo(view);  // the same pixels in a matrix whose rows are not contiguous
  EXPECT_TRUE(samePixels(a, view));
  for (const cv::Point p : {cv::Point(0, 0), cv::Point(4, 6), cv::Point(2, 3)}) {
    cv::Mat1b b = a.clone();
    b(p) ^= 1;
    EXPECT_FALSE(samePixels(a, b)) << p;
  }
  EXPECT_FALSE(samePixels(a, a.t()));
  BScan image(cv::Mat1b(a.rows, a.cols, uchar(90)), ImageGeometry{});
  EXPECT_TRUE(frameDropped(image, image, true));
  EXPECT_FALSE(frameDropped(image, image, false));
  BScan black(cv::Mat1b::zeros(a.rows, a.cols), ImageGeometry{});
  EXPECT_TRUE(frameDropped(black, image, false));
}

TEST(Controller, StopsWithZeroVelocityWhenTheObjectIsLost) {
  Taught t;
  Frame f = t.frame(0, t.config.probe.initial.matrix());
  EXPECT_EQ(t.controller->step(f, f.received_s).status, RunStatus::running);
  Frame empty = f;
  empty.image.pixels.setTo(120);  // lit, but no object in it
  empty.time_s = empty.received_s = 1 / t.config.servo.rate_hz;
  const ControlStep c = t.controller->step(empty, empty.received_s);
  EXPECT_EQ(c.status, RunStatus::object_lost);
  EXPECT_TRUE(c.v.isZero());
  f.time_s = f.received_s = 2 / t.config.servo.rate_hz;
  const ControlStep later = t.controller->step(f, f.received_s);
  EXPECT_EQ(later.status, RunStatus::object_lost);  // a stop is final
  EXPECT_TRUE(later.v.isZero());
  EXPECT_FALSE(later.measured);
}

TEST(Controller, AFrameOlderThanTheAgeLimitStopsTheRunStale) {
  Taught t;  // igtl.max_frame_age_ms 500 by default
  Frame f = t.frame(0, t.config.probe.initial.matrix());
  EXPECT_EQ(t.controller->step(f, f.received_s + 0.4).status, RunStatus::running);
  f = t.frame(1, t.config.probe.initial.matrix());
  const ControlStep c = t.controller->step(f, f.received_s + 0.6);
  EXPECT_EQ(c.status, RunStatus::stale_frame);
  EXPECT_TRUE(c.v.isZero());
  EXPECT_FALSE(c.measured);
}

TEST(Controller, DropsAndCountsAFrameOlderThanTheLastOne) {
  Taught t;
  const Frame first = t.frame(5, t.config.probe.initial.matrix());
  t.controller->step(first, first.received_s);
  Frame old = t.frame(3, t.config.probe.initial.matrix());
  old.received_s = first.received_s;
  const ControlStep c = t.controller->step(old, old.received_s);
  EXPECT_TRUE(c.out_of_order);
  EXPECT_TRUE(c.frame_dropped);
  EXPECT_TRUE(c.v.isZero());
  EXPECT_EQ(c.status, RunStatus::running);
  EXPECT_EQ(t.controller->outOfOrderFrames(), 1);
}

TEST(Controller, RunsUntilMaxIterationsAndSaysSo) {
  Taught t([](Config& c) { c.servo.max_iterations = 3; });
  for (int k = 0; k < 3; ++k) {
    const Frame f = t.frame(k, t.config.probe.initial.matrix());
    const ControlStep c = t.controller->step(f, f.received_s);
    EXPECT_EQ(c.status, k < 2 ? RunStatus::running : RunStatus::max_iterations) << k;
    EXPECT_FALSE(c.v.isZero());  // the last command is still sent
  }
  EXPECT_FALSE(stopsAtOnce(RunStatus::max_iterations));
  EXPECT_TRUE(stopsAtOnce(RunStatus::object_lost));
}

TEST(Controller, RefusesToTeachFromAnImageWithoutAnObject) {
  Taught t;
  BScan empty(t.config.image);
  empty.pixels.setTo(120);
  std::string why;
  EXPECT_FALSE(t.controller->teach(empty, t.config.probe.desired.matrix(), &why));
  EXPECT_FALSE(t.controller->taught());
  EXPECT_NE(why.find("no_initial_circle"), std::string::npos) << why;
}

TEST(Controller, TheSweepRunsOnTheFiveFeaturesAndTheCurrentLWhateverTheApproachUsed) {
  // (S1): n is the null vector of the current five-feature L, so the law from the sweep on is on
  // those; the approach keeps servo.features and servo.interaction.
  for (const auto& [features, interaction] :
       {std::pair{FeatureSet::six, InteractionKind::current}, std::pair{FeatureSet::five, InteractionKind::mean}}) {
    Taught t([&](Config& c) {
      c.servo.features = features;
      c.servo.interaction = interaction;
      c.servo.plane_search.method = PlaneSearchKind::ncc;
    });
    const int rows = features == FeatureSet::six ? 6 : 5;
    EXPECT_TRUE(t.controller->law() == (Law{interaction, rows}));
    const int hold = t.config.servo.convergence.hold_frames;
    for (int k = 0; k <= hold; ++k) {
      const Frame f = t.frame(k, t.config.probe.desired.matrix());
      const ControlStep c = t.controller->step(f, f.received_s);
      ASSERT_EQ(c.status, RunStatus::running) << c.message;
      EXPECT_EQ(c.error.size(), rows);  // measured and logged as configured throughout
    }
    ASSERT_EQ(t.controller->planeSearch()->phase(), SearchPhase::sweep);
    EXPECT_TRUE(t.controller->law() == (Law{InteractionKind::current, 5}));
  }
}
