#include "cathnav/app/sim_lab.hpp"

namespace cathnav::app {

namespace {
/// The rotary stages power up at their zero-reference switch edge (handle 0), as cathnav-sim's
/// do; the catheter is placed with its knob and twist there.
PtyCathLabOptions withRotariesAtZero(PtyCathLabOptions o) {
  o.plant.start_handle.twist_deg = 0.0;
  o.plant.start_handle.knob_deg = 0.0;
  return o;
}
}  // namespace

/// The plant advanced to each frame's time with where the stages really are.
class PtyCathLab::CoupledSource final : public sim::TrackerSource {
 public:
  CoupledSource(sim::CathLabPlant& plant, const sim::StageMotionSource& stages) : plant_(plant), stages_(stages) {}
  sim::TrackerSample sample(double t_s) override {
    plant_.advance(stages_.actualHandlePosition(t_s), t_s);
    return plant_.measure(t_s);
  }

 private:
  sim::CathLabPlant& plant_;
  const sim::StageMotionSource& stages_;
};

PtyCathLab::PtyCathLab(const config::AppConfig& cfg, PtyCathLabOptions options, const Clock& clock)
    : clock_(clock),
      options_(withRotariesAtZero(std::move(options))),
      robot_(cfg.robot),
      plant_(options_.plant, options_.seed),
      vxm_(sim::VxmConfig::forRobot(cfg.robot), cfg.robot, sim::robotStages(cfg.robot, options_.plant.start_handle), clock.now_s()),
      vxm_runner_(vxm_, clock),
      motion_(vxm_runner_, vxm_) {
  vxm_.setFaults(options_.faults);
  coupled_ = std::make_unique<CoupledSource>(plant_, motion_);
  tracker_source_ = std::make_unique<sim::FaultInjectingTrackerSource>(*coupled_, options_.faults);
  aurora_ = std::make_unique<sim::AuroraEmulator>(*tracker_source_, sim::AuroraConfig::defaults(), clock.now_s());
  aurora_->setLineFaults(options_.faults.aurora, options_.seed ^ 0x41555230ull);
  aurora_runner_ = std::make_unique<sim::PtyDeviceRunner>(*aurora_, clock);
  encoder_source_ = std::make_unique<sim::StageEncoderSource>(motion_, robot_);
  encoder_line_ = std::make_unique<sim::EncoderLineEmulator>(*encoder_source_, clock.now_s());
  encoder_line_->setFaults(options_.faults);
  encoder_runner_ = std::make_unique<sim::PtyDeviceRunner>(*encoder_line_, clock);
}

PtyCathLab::~PtyCathLab() { stop(); }

void PtyCathLab::start() {
  if (started_) return;
  started_ = true;
  vxm_runner_.start();
  aurora_runner_->start();
  encoder_runner_->start();
}

void PtyCathLab::stop() {
  if (!started_) return;
  started_ = false;
  encoder_runner_->stop();
  aurora_runner_->stop();
  vxm_runner_.stop();
}

const std::string& PtyCathLab::auroraPath() const { return aurora_runner_->slavePath(); }
const std::string& PtyCathLab::vxmPath() const { return vxm_runner_.slavePath(); }
const std::string& PtyCathLab::encoderPath() const { return encoder_runner_->slavePath(); }

void PtyCathLab::closeAuroraLine() {
  aurora_runner_->withDevice([&](sim::SerialDevice&) {
    sim::LineFaults f = options_.faults.aurora;
    f.close_after_s = clock_.now_s();
    aurora_->setLineFaults(f, options_.seed ^ 0x41555231ull);
    return 0;
  });
}

void PtyCathLab::setAuroraReplyFaults(double garble_fraction, double bad_crc_fraction) {
  aurora_runner_->withDevice([&](sim::SerialDevice&) {
    sim::LineFaults f = options_.faults.aurora;
    f.replies.garble_fraction = garble_fraction;
    f.replies.bad_crc_fraction = bad_crc_fraction;
    aurora_->setLineFaults(f, options_.seed ^ 0x41555232ull);
    return 0;
  });
}

void PtyCathLab::freezeVxm() {
  vxm_runner_.withDevice([&](sim::SerialDevice&) {
    sim::FaultPlan plan = options_.faults;
    plan.vxm_freeze_after_s = clock_.now_s();
    vxm_.setFaults(plan);
    return 0;
  });
}

void PtyCathLab::pressVxmStopInput() {
  vxm_runner_.withDevice([&](sim::SerialDevice&) {
    vxm_.pressStopInput(clock_.now_s());
    return 0;
  });
}

void PtyCathLab::powerCycleVxm() {
  vxm_runner_.withDevice([&](sim::SerialDevice&) {
    vxm_.setFaults(options_.faults);
    vxm_.powerCycle(clock_.now_s());
    return 0;
  });
}

void PtyCathLab::sensorMissing(sim::SensorSlot slot, double from_s, double to_s) { plant_.forceSensorMissing(slot, from_s, to_s); }

void PtyCathLab::referenceOutOfVolume(double from_s, double to_s) { plant_.forceReferenceOutOfVolume(from_s, to_s); }

sim::PlantTruth PtyCathLab::truth() const { return plant_.truth(); }

std::vector<std::string> PtyCathLab::landmarkNames() const {
  std::vector<std::string> names;
  for (const auto& l : plant_.landmarks()) names.push_back(l.name);
  return names;
}

}  // namespace cathnav::app
