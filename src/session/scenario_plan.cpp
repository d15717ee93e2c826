#include "cathnav/session/scenario_plan.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "cathnav/common/numbers.hpp"

namespace cathnav::session {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct KindDefaults {
  double twist_deg, knob_deg, travel_mm, step;
};

// §4.3.2: the amplitudes and step sizes of the four experiments (see the header's table).
KindDefaults defaultsFor(ScenarioKind k) {
  switch (k) {
    case ScenarioKind::Twist: return {360.0, 0.0, 0.0, 5.0};
    case ScenarioKind::Deflection: return {0.0, 45.0, 0.0, 1.0};
    case ScenarioKind::Combined: return {360.0, 36.0, 0.0, 10.0};
    case ScenarioKind::Full: return {400.0, 40.0, 50.0, 10.0};
  }
  return {0, 0, 0, 1};
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

}  // namespace

ScenarioSpec::ScenarioSpec() : twist_amplitude_deg(kNaN), knob_amplitude_deg(kNaN), travel_amplitude_mm(kNaN) {}

const char* scenarioKindName(ScenarioKind k) {
  switch (k) {
    case ScenarioKind::Twist: return "twist";
    case ScenarioKind::Deflection: return "deflection";
    case ScenarioKind::Combined: return "combined";
    case ScenarioKind::Full: return "full";
  }
  return "?";
}

const char* scenarioProfileName(ScenarioProfile p) {
  switch (p) {
    case ScenarioProfile::Linear: return "linear";
    case ScenarioProfile::Sinusoidal: return "sinusoidal";
  }
  return "?";
}

ScenarioKind scenarioKindFromString(const std::string& s) {
  for (ScenarioKind k : {ScenarioKind::Twist, ScenarioKind::Deflection, ScenarioKind::Combined, ScenarioKind::Full}) {
    if (s == scenarioKindName(k)) return k;
  }
  throw std::invalid_argument("unknown scenario '" + s + "' (twist, deflection, combined or full)");
}

ScenarioProfile scenarioProfileFromString(const std::string& s) {
  if (s == "linear") return ScenarioProfile::Linear;
  if (s == "sinusoidal") return ScenarioProfile::Sinusoidal;
  throw std::invalid_argument("unknown profile '" + s + "' (linear or sinusoidal)");
}

ScenarioPlan planScenario(const ScenarioSpec& spec_in, const model::HandlePosition& start, const model::RobotParams& robot) {
  if (spec_in.repetitions < 1) throw std::invalid_argument("scenario: repetitions must be at least 1");
  if (!std::isfinite(spec_in.step)) throw std::invalid_argument("scenario: step must be finite");
  const KindDefaults d = defaultsFor(spec_in.kind);
  ScenarioPlan plan;
  plan.spec = spec_in;
  plan.start = start;
  ScenarioSpec& spec = plan.spec;
  if (!(spec.step > 0.0)) spec.step = d.step;
  const bool twist = spec.kind != ScenarioKind::Deflection;
  const bool knob = spec.kind != ScenarioKind::Twist;
  const bool travel = spec.kind == ScenarioKind::Full;
  auto amplitude = [](double given, double fallback, bool used, const char* name) {
    if (!used) return 0.0;
    const double a = std::isnan(given) ? fallback : given;
    if (!std::isfinite(a) || a == 0.0) throw std::invalid_argument(std::string("scenario: ") + name + " amplitude must be finite and non-zero");
    return a;
  };
  spec.twist_amplitude_deg = amplitude(spec.twist_amplitude_deg, d.twist_deg, twist, "twist");
  spec.knob_amplitude_deg = amplitude(spec.knob_amplitude_deg, d.knob_deg, knob, "knob");
  spec.travel_amplitude_mm = amplitude(spec.travel_amplitude_mm, d.travel_mm, travel, "travel");

  const double lead = std::abs(twist ? spec.twist_amplitude_deg : spec.knob_amplitude_deg);
  const int m = std::max(1, static_cast<int>(std::ceil(lead / spec.step - 1e-9)));
  plan.steps_per_sweep = m;

  // The top of the sweep must be reachable; both shapes stay between 0 and 1, so checking the
  // start and the start + amplitude covers every sample.
  const model::HandlePosition top{start.travel_mm + spec.travel_amplitude_mm, start.twist_deg + spec.twist_amplitude_deg,
                                  start.knob_deg + spec.knob_amplitude_deg};
  for (const model::HandlePosition* h : {&start, &top}) {
    for (auto a : model::kAllAxes) {
      const auto& ax = robot.axis(a);
      const double v = model::handleValue(*h, a);
      if (!ax.withinLimits(v)) {
        throw std::invalid_argument(std::string("scenario ") + scenarioKindName(spec.kind) + ": " + model::axisName(a) + " " +
                                    fmt(v) + " is outside the robot's range [" + fmt(ax.min_units) + ", " +
                                    fmt(ax.max_units) + "]; choose a smaller amplitude or another start pose");
      }
    }
  }

  auto shape = [&](int k) {
    const double u = static_cast<double>(k) / m;  // 0 … 2
    if (spec.profile == ScenarioProfile::Linear) return 1.0 - std::abs(1.0 - u);
    return 0.5 * (1.0 - std::cos(kPi * u));
  };
  plan.points.reserve(static_cast<std::size_t>(spec.repetitions) * static_cast<std::size_t>(2 * m));
  for (int rep = 0; rep < spec.repetitions; ++rep) {
    for (int k = 0; k < 2 * m; ++k) {
      const double s = k == 0 ? 0.0 : shape(k);
      ScenarioPoint p;
      p.repetition = rep;
      p.step = k;
      p.pose = start;
      p.pose.twist_deg += s * spec.twist_amplitude_deg;
      p.pose.knob_deg += s * spec.knob_amplitude_deg;
      p.pose.travel_mm += s * spec.travel_amplitude_mm;
      plan.points.push_back(p);
    }
  }
  return plan;
}

}  // namespace cathnav::session
