#pragma once
// The simulated cath lab on pseudo-terminals, in this process: the plant (catheter, heart,
// anatomy, tracker errors) watched by the Aurora emulator, moved by the VXM pair emulator and
// its stages, with the encoder line — each device on its own pseudo-terminal, driven in real
// time by a PtyDeviceRunner. The application opens the terminals with its real drivers, exactly
// as it opens /dev/ttyUSB0, so everything from the bytes up is exercised.
//
// This is what `cathnav-cli navigate --sim` starts and what the end-to-end tests use; unlike a
// spawned cathnav-sim process it lets a test inject faults at the moment it chooses
// (closeAuroraLine, freezeVxm, sensorMissing, …).
#include <memory>
#include <string>

#include "cathnav/common/clock.hpp"
#include "cathnav/config/app_config.hpp"
#include "cathnav/sim/aurora_emulator.hpp"
#include "cathnav/sim/encoder_line_emulator.hpp"
#include "cathnav/sim/encoder_source.hpp"
#include "cathnav/sim/fault_plan.hpp"
#include "cathnav/sim/fault_tracker_source.hpp"
#include "cathnav/sim/plant.hpp"
#include "cathnav/sim/pty_port.hpp"
#include "cathnav/sim/vxm_emulator.hpp"

namespace cathnav::app {

struct PtyCathLabOptions {
  sim::PlantParams plant;   ///< the plant (defaults: PlantParams{}); stages power up at its start_handle
  std::uint64_t seed = 1;
  sim::FaultPlan faults;    ///< faults from the start (line faults, spans in lab-clock seconds)
};

class PtyCathLab {
 public:
  /// `clock` must outlive the lab; device times are its times.
  PtyCathLab(const config::AppConfig& cfg, PtyCathLabOptions options, const Clock& clock);
  ~PtyCathLab();
  PtyCathLab(const PtyCathLab&) = delete;
  PtyCathLab& operator=(const PtyCathLab&) = delete;

  void start();
  void stop();

  const std::string& auroraPath() const;
  const std::string& vxmPath() const;
  const std::string& encoderPath() const;
  /// Where the stages stand at power-up (the VXM registers read 0 there).
  model::HandlePosition powerOnHandle() const { return options_.plant.start_handle; }

  // ---- faults at a moment of the test's choosing ---------------------------------------------
  /// The Aurora hangs up its line now (like an unplugged cable).
  void closeAuroraLine();
  /// From now on a fraction of the Aurora's replies is garbled and/or has a wrong CRC.
  void setAuroraReplyFaults(double garble_fraction, double bad_crc_fraction);
  /// From now on the VXM never reports the end of a run ('^').
  void freezeVxm();
  /// Switch the VXM pair off and on (its registers restart at 0); clears a freeze.
  void powerCycleVxm();
  /// The VXM's Stop input goes active now (its front-panel Stop, or an e-stop on input 4).
  void pressVxmStopInput();
  void sensorMissing(sim::SensorSlot slot, double from_s, double to_s);
  void referenceOutOfVolume(double from_s, double to_s);

  /// Where the stages really are now (the VXM pair's carriages, not its registers).
  model::HandlePosition actualHandle() const { return motion_.actualHandlePosition(clock_.now_s()); }
  /// Ground truth (tip, targets, contact).
  sim::PlantTruth truth() const;
  sim::CathLabPlant& plant() { return plant_; }
  /// Landmark names of the plant ("high_ra", …).
  std::vector<std::string> landmarkNames() const;

 private:
  class CoupledSource;
  const Clock& clock_;
  PtyCathLabOptions options_;
  model::RobotParams robot_;
  sim::CathLabPlant plant_;
  sim::VxmPair vxm_;
  sim::PtyDeviceRunner vxm_runner_;
  sim::LockedStageMotionSource motion_;
  std::unique_ptr<CoupledSource> coupled_;
  std::unique_ptr<sim::FaultInjectingTrackerSource> tracker_source_;
  std::unique_ptr<sim::AuroraEmulator> aurora_;
  std::unique_ptr<sim::PtyDeviceRunner> aurora_runner_;
  std::unique_ptr<sim::StageEncoderSource> encoder_source_;
  std::unique_ptr<sim::EncoderLineEmulator> encoder_line_;
  std::unique_ptr<sim::PtyDeviceRunner> encoder_runner_;
  bool started_ = false;
};

}  // namespace cathnav::app
