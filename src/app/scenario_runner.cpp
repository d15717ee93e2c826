#include "cathnav/app/scenario_runner.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "cathnav/common/text_format.hpp"

namespace cathnav::app {
namespace {

// How long a sample waits for a usable frame before it is recorded anyway (the analysis then
// leaves it out and says so).
constexpr double kUsableFrameWait_s = 1.0;


/// Commands `pose` as a motorized set point and cycles until the navigator holds it.
void holdPose(VirtualSession& s, const model::HandlePosition& pose, double timeout_s, const std::string& what) {
  using control::NavState;
  NavRequest r;
  r.kind = NavRequest::Kind::MotorizedGoal;
  r.motorized.travel_mm = pose.travel_mm;
  r.motorized.twist_deg = pose.twist_deg;
  r.motorized.knob_deg = pose.knob_deg;
  s.request(r);
  const double t_request = s.now_s() + s.framePeriod_s();
  const bool held = s.runUntil([&] {
    const control::NavStatus& st = s.navigator().status();
    if (st.state == NavState::Fault || st.state == NavState::Stopped || st.state == NavState::Stalled) return true;
    return st.state == NavState::Holding && st.reached_at_s >= t_request - 1e-9;
  }, timeout_s);
  const control::NavStatus& st = s.navigator().status();
  if (!held || st.state != NavState::Holding) {
    throw std::runtime_error("scenario: " + what + " not held within " + formatNumber(timeout_s) + " s (navigator " +
                             control::navStateName(st.state) + (st.message.empty() ? "" : ": " + st.message) + ")");
  }
}

}  // namespace

ScenarioResult runScenario(const config::AppConfig& cfg, const sim::PlantParams& plant, const ScenarioRunOptions& o,
                           const std::function<void(const ScenarioProgress&)>& on_progress) {
  if (!(o.settle_s >= 0.0) || !(o.step_timeout_s > 0.0) || !(o.preroll_s >= 0.0)) {
    throw std::invalid_argument("scenario: settle, step timeout and preroll must be ≥ 0 (timeout > 0)");
  }
  if (o.pressure_mmHg && !std::isfinite(*o.pressure_mmHg)) throw std::invalid_argument("scenario: pressure must be finite");
  ScenarioResult res;
  const model::HandlePosition start = o.start.value_or(plant.start_handle);
  res.plan = session::planScenario(o.spec, start, cfg.robot);  // throws before anything is created
  const session::ScenarioSpec& spec = res.plan.spec;

  VirtualSessionOptions so = o.session;
  so.meta["session.kind"] = "scenario";
  so.meta["scenario.kind"] = session::scenarioKindName(spec.kind);
  so.meta["scenario.profile"] = session::scenarioProfileName(spec.profile);
  so.meta["scenario.repetitions"] = std::to_string(spec.repetitions);
  so.meta["scenario.step"] = formatNumber(spec.step);
  so.meta["scenario.steps_per_cycle"] = std::to_string(res.plan.stepsPerCycle());
  so.meta["scenario.twist_amplitude_deg"] = formatNumber(spec.twist_amplitude_deg);
  so.meta["scenario.knob_amplitude_deg"] = formatNumber(spec.knob_amplitude_deg);
  so.meta["scenario.travel_amplitude_mm"] = formatNumber(spec.travel_amplitude_mm);
  so.meta["scenario.start"] = formatNumber(start.travel_mm) + "," + formatNumber(start.twist_deg) + "," + formatNumber(start.knob_deg);
  if (!o.condition.empty()) so.meta["condition"] = o.condition;
  if (o.pressure_mmHg) so.meta["sim.pressure_mmHg"] = formatNumber(*o.pressure_mmHg);

  VirtualSession s(cfg, plant, so);
  if (o.pressure_mmHg) s.lab().plant().setChamberPressure(*o.pressure_mmHg);
  s.request(NavRequest::setMode(control::NavMode::Motorized));
  s.runFor(o.preroll_s);
  holdPose(s, start, o.step_timeout_s, "the start pose");
  res.start = s.lab().robotState().position;

  ScenarioProgress p;
  p.repetitions = spec.repetitions;
  p.steps_per_cycle = res.plan.stepsPerCycle();
  p.total = res.plan.points.size();
  for (const session::ScenarioPoint& pt : res.plan.points) {
    holdPose(s, pt.pose, o.step_timeout_s,
             "step " + std::to_string(pt.step + 1) + " of repetition " + std::to_string(pt.repetition + 1));
    s.runFor(o.settle_s);
    // A frame the tracker lost (a missing coil, a bad RMS) is no sample: take the next usable one.
    if (!s.last().cycle.tip_measured_o1_mm.allFinite()) {
      s.runUntil([&] { return s.last().cycle.tip_measured_o1_mm.allFinite(); }, kUsableFrameWait_s);
    }
    s.record(session::ScenarioStepRecord{s.now_s(), pt.repetition, pt.step, pt.pose.travel_mm, pt.pose.twist_deg,
                                         pt.pose.knob_deg});
    ++res.samples;
    if (on_progress) {
      p.repetition = pt.repetition + 1;
      p.step = pt.step + 1;
      p.done = res.samples;
      p.virtual_time_s = s.now_s() - s.startTime_s();
      on_progress(p);
    }
  }
  holdPose(s, start, o.step_timeout_s, "the return to the start pose");
  s.runFor(o.settle_s);
  res.end = s.lab().robotState().position;
  res.returned_to_start = true;
  for (auto a : model::kAllAxes) {
    const double tol = cfg.robot.axis(a).unitsPerStep() * (1.0 + 1e-9);
    res.returned_to_start = res.returned_to_start && std::abs(model::handleValue(res.end, a) - model::handleValue(start, a)) <= tol;
  }
  res.cycles = s.cycles();
  res.virtual_time_s = s.now_s() - s.startTime_s() - s.framePeriod_s();
  res.recorder = s.close();
  return res;
}

}  // namespace cathnav::app
