#pragma once
/** \file ServoLoop.h
 *  The closed loop of the paper on the simulator: teach by showing at probe.desired (s*), then
 *  servo from probe.initial, the probe free-flying (SimulatedProbe, wMp ← wMp exp(v dt)) moved at
 *  servo.rate_hz, the B-scans sliced from the simulator's volume (SimulatedScanner). The control
 *  is the Controller's, which knows nothing of the simulator; the simulator's ground truth goes
 *  to the records (SimulationTruth) and to the result (the Dice of the final section), and with
 *  model.kind ground_truth its true normals are the controller's normal model. */
#include <memory>
#include <optional>

#include "usvs/Config.h"
#include "usvs/Controller.h"
#include "usvs/GroundTruth.h"
#include "usvs/ServoSession.h"
#include "usvs/Simulator.h"
#include "usvs/StageTimer.h"

namespace usvs {

/** The visual servoing loop on the simulator. */
class ServoLoop {
 public:
  /** \param simulator the volume and virtual probe (must outlive the loop)
   *  \param record_truth compute the true section of every frame for the records (the
   *  simulator's bookkeeping, not part of the loop a robot would run: bench turns it off) */
  ServoLoop(const Config& config, Simulator& simulator, bool record_truth = true);

  /** Learns s* at probe.desired (Controller::teach()).
   *  \throws InputError naming probe.desired when the section cannot be segmented there, or
   *  contour.teach_seed_px when no circle can be grown from that seed. */
  const Teaching& teach();
  /** Servos from probe.initial until a stop condition; teach() first. */
  RunResult run(ServoObserver* observer);
  const StageTimer& timer() const { return timer_; }

 private:
  Config config_;
  Simulator& simulator_;
  std::unique_ptr<SurfaceNormalModel> model_;
  StageTimer timer_;
  Controller controller_;
  std::optional<TrueSection> desired_truth_;
  bool record_truth_;
};

/** The normal model that config.model describes; \p object is the simulated object, for
 *  model.kind ground_truth (Simulator::object(), null without one): a simulated driver hands its
 *  true normals to the controller as one more SurfaceNormalModel.
 *  \throws std::invalid_argument for ground_truth without an object (the config loader refuses
 *  that combination first). */
std::unique_ptr<SurfaceNormalModel> makeNormalModel(const ModelConfig& config, const ObjectShape* object);

}  // namespace usvs
