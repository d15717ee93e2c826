#include "cathnav/app/session_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "cathnav/app/nav_bench.hpp"
#include "cathnav/common/numbers.hpp"
#include "cathnav/common/text_format.hpp"
#include "cathnav/config/toml_reader.hpp"
#include "cathnav/control/dls.hpp"
#include "cathnav/control/estimation.hpp"
#include "cathnav/model/kinematics.hpp"

namespace cathnav::app {
namespace {

// The navigator's own rule for giving up on a warm start (3.9) and searching afresh (3.8).
constexpr double kRefineGiveUpResidual_mm = 6.0;

const Eigen::Vector3d kNaN3 = Eigen::Vector3d::Constant(kNaN);

double wrapToPi(double a) { return a - 2.0 * model::kPi * std::floor((a + model::kPi) / (2.0 * model::kPi)); }


std::string vec(const Eigen::Vector3d& v) { return formatNumber(v.x()) + "," + formatNumber(v.y()) + "," + formatNumber(v.z()); }

double parseDouble(const std::string& word, const std::string& text) {
  if (text.empty()) throw std::invalid_argument("nav_request: empty number in '" + word + "'");
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) throw std::invalid_argument("nav_request: bad number in '" + word + "'");
  return v;
}

Eigen::Vector3d parseVec(const std::string& word, const std::string& text) {
  Eigen::Vector3d v;
  std::size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t comma = text.find(',', start);
    const bool last = i == 2;
    if (last != (comma == std::string::npos)) throw std::invalid_argument("nav_request: '" + word + "' needs three numbers");
    v(i) = parseDouble(word, text.substr(start, last ? std::string::npos : comma - start));
    start = comma + 1;
  }
  return v;
}

bool parseBool(const std::string& word, const std::string& text) {
  if (text == "1") return true;
  if (text == "0") return false;
  throw std::invalid_argument("nav_request: '" + word + "' must be 0 or 1");
}

// The word before the first space, and key=value pairs after it.
struct Words {
  std::string kind;
  std::map<std::string, std::string> values;
  std::map<std::string, std::string> words;  // key → the whole word, for messages
};

Words split(const std::string& text) {
  Words w;
  std::istringstream in(text);
  in >> w.kind;
  if (w.kind.empty()) throw std::invalid_argument("nav_request: empty");
  std::string word;
  while (in >> word) {
    const std::size_t eq = word.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument("nav_request: expected key=value, got '" + word + "'");
    const std::string key = word.substr(0, eq);
    if (!w.values.emplace(key, word.substr(eq + 1)).second) throw std::invalid_argument("nav_request: '" + key + "' given twice");
    w.words[key] = word;
  }
  return w;
}

const std::string& need(const Words& w, const std::string& key) {
  const auto it = w.values.find(key);
  if (it == w.values.end()) throw std::invalid_argument("nav_request: " + w.kind + " needs " + key + "=");
  return it->second;
}

void noOthers(const Words& w, std::initializer_list<const char*> allowed) {
  for (const auto& [k, v] : w.values) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || k == a;
    if (!ok) throw std::invalid_argument("nav_request: unknown key '" + k + "' for " + w.kind);
  }
}

// SQLite stores −0.0 as the integer 0: normalise so that a value and its round trip are equal.
double pz(double v) { return v + 0.0; }

std::string calibNumber(double v) {
  std::string s = formatNumber(v);
  // TOML reads "4" as an integer; keep every element a float.
  if (s.find_first_of(".eEni") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

// ---- tracker frames ---------------------------------------------------------------------------

session::TrackerFrameRecord trackerFrameRecord(const control::TrackerFrame& frame) {
  session::TrackerFrameRecord r;
  r.frame_number = frame.frame_number;
  r.t_s = frame.timestamp_s;
  r.system_status = 0;
  for (int i = 0; i < control::kTrackedCoilCount; ++i) {
    const control::TrackedSensor& s = frame.sensors[static_cast<std::size_t>(i)];
    session::SensorSample out;
    out.port = i + 1;
    out.status = s.valid ? session::SensorStatus::Ok : session::SensorStatus::Missing;
    if (s.valid) {
      out.position_mm = s.pose.position_mm;
      out.orientation = s.pose.orientation;
    }
    out.rms_error = std::isfinite(s.rms_error) ? s.rms_error : 0.0;
    r.sensors.push_back(out);
  }
  return r;
}

control::TrackerFrame navigatorFrame(const session::TrackerFrameRecord& record) {
  control::TrackerFrame f;
  f.timestamp_s = pz(record.t_s);
  f.frame_number = static_cast<std::uint32_t>(record.frame_number);
  const std::size_t n = std::min<std::size_t>(record.sensors.size(), control::kTrackedCoilCount);
  for (std::size_t i = 0; i < n; ++i) {
    const session::SensorSample& s = record.sensors[i];
    control::TrackedSensor& o = f.sensors[i];
    const Eigen::Quaterniond& q = s.orientation;
    o.valid = s.status == session::SensorStatus::Ok && s.position_mm.allFinite() && q.coeffs().allFinite();
    if (o.valid) {
      o.pose.position_mm = {pz(s.position_mm.x()), pz(s.position_mm.y()), pz(s.position_mm.z())};
      o.pose.orientation = Eigen::Quaterniond(pz(q.w()), pz(q.x()), pz(q.y()), pz(q.z()));
    }
    o.rms_error = std::isfinite(s.rms_error) ? pz(s.rms_error) : 0.0;
  }
  return f;
}

// ---- operator calls -----------------------------------------------------------------------------

std::string encodeNavRequest(const NavRequest& r) {
  using K = NavRequest::Kind;
  switch (r.kind) {
    case K::SetMode: return std::string("set_mode mode=") + control::navModeName(r.mode);
    case K::AutomaticGoal:
      return std::string("automatic_goal source=") +
             (r.automatic.source == control::TargetSource::ReferenceSensor ? "reference" : "typed") +
             " on_tissue=" + (r.automatic.on_tissue ? "1" : "0") + " target=" + vec(r.automatic.target_tracker_mm);
    case K::MotorizedGoal: {
      std::string s = "motorized_goal";
      if (r.motorized.travel_mm) s += " travel=" + formatNumber(*r.motorized.travel_mm);
      if (r.motorized.twist_deg) s += " twist=" + formatNumber(*r.motorized.twist_deg);
      if (r.motorized.knob_deg) s += " knob=" + formatNumber(*r.motorized.knob_deg);
      return s;
    }
    case K::Jog: return std::string("jog axis=") + model::axisName(r.jog.axis) + " velocity=" + formatNumber(r.jog.velocity_units_s);
    case K::Assisted:
      return "assisted direction=" + vec(r.assisted.direction_falcon) + " t=" + formatNumber(r.assisted.timestamp_s);
    case K::Finish: return "finish";
    case K::MarkUndo: return "mark_undo";
    case K::StartUndo: return "start_undo";
  }
  return "finish";
}

NavRequest decodeNavRequest(const std::string& text) {
  const Words w = split(text);
  NavRequest r;
  using K = NavRequest::Kind;
  if (w.kind == "set_mode") {
    noOthers(w, {"mode"});
    r.kind = K::SetMode;
    const std::string& m = need(w, "mode");
    bool found = false;
    for (auto mode : {control::NavMode::Motorized, control::NavMode::Assisted, control::NavMode::Automatic}) {
      if (m == control::navModeName(mode)) {
        r.mode = mode;
        found = true;
      }
    }
    if (!found) throw std::invalid_argument("nav_request: unknown mode '" + m + "'");
  } else if (w.kind == "automatic_goal") {
    noOthers(w, {"source", "on_tissue", "target"});
    r.kind = K::AutomaticGoal;
    const std::string& src = need(w, "source");
    if (src == "reference") {
      r.automatic.source = control::TargetSource::ReferenceSensor;
    } else if (src == "typed") {
      r.automatic.source = control::TargetSource::TypedPoint;
    } else {
      throw std::invalid_argument("nav_request: unknown target source '" + src + "'");
    }
    r.automatic.on_tissue = parseBool(w.words.at("on_tissue"), need(w, "on_tissue"));
    r.automatic.target_tracker_mm = parseVec(w.words.at("target"), need(w, "target"));
  } else if (w.kind == "motorized_goal") {
    noOthers(w, {"travel", "twist", "knob"});
    r.kind = K::MotorizedGoal;
    if (w.values.count("travel")) r.motorized.travel_mm = parseDouble(w.words.at("travel"), w.values.at("travel"));
    if (w.values.count("twist")) r.motorized.twist_deg = parseDouble(w.words.at("twist"), w.values.at("twist"));
    if (w.values.count("knob")) r.motorized.knob_deg = parseDouble(w.words.at("knob"), w.values.at("knob"));
  } else if (w.kind == "jog") {
    noOthers(w, {"axis", "velocity"});
    r.kind = K::Jog;
    const std::string& a = need(w, "axis");
    bool found = false;
    for (auto axis : model::kAllAxes) {
      if (a == model::axisName(axis)) {
        r.jog.axis = axis;
        found = true;
      }
    }
    if (!found) throw std::invalid_argument("nav_request: unknown axis '" + a + "'");
    r.jog.velocity_units_s = parseDouble(w.words.at("velocity"), need(w, "velocity"));
  } else if (w.kind == "assisted") {
    noOthers(w, {"direction", "t"});
    r.kind = K::Assisted;
    r.assisted.direction_falcon = parseVec(w.words.at("direction"), need(w, "direction"));
    r.assisted.timestamp_s = parseDouble(w.words.at("t"), need(w, "t"));
  } else if (w.kind == "finish" || w.kind == "mark_undo" || w.kind == "start_undo") {
    noOthers(w, {});
    r.kind = w.kind == "finish" ? K::Finish : w.kind == "mark_undo" ? K::MarkUndo : K::StartUndo;
  } else {
    throw std::invalid_argument("nav_request: unknown request '" + w.kind + "'");
  }
  return r;
}

// ---- calibration ------------------------------------------------------------------------------

std::string calibrationText(const model::CalibrationVectors& c) {
  std::ostringstream o;
  o << "# calibration vectors in force (Alg 3.1/3.2), each in its own sensor's frame, mm\n";
  auto line = [&](const char* key, const Eigen::Vector3d& v) {
    o << key << " = [" << calibNumber(v.x()) << ", " << calibNumber(v.y()) << ", " << calibNumber(v.z()) << "]\n";
  };
  line("v1_mm", c.v1_sensor);
  line("v4_mm", c.v4_sensor);
  line("v6_mm", c.v6_sensor);
  return o.str();
}

model::CalibrationVectors parseCalibrationText(const std::string& text, const std::string& name) {
  config::TomlReader r = config::TomlReader::fromString(text, name);
  auto v3 = [&](const char* key) {
    const std::vector<double> v = r.numbers(key, 3, -1000.0, 1000.0);
    return Eigen::Vector3d(v[0], v[1], v[2]);
  };
  model::CalibrationVectors c;
  c.v1_sensor = v3("v1_mm");
  c.v4_sensor = v3("v4_mm");
  c.v6_sensor = v3("v6_mm");
  r.finish();
  return c;
}

// ---- robot state --------------------------------------------------------------------------------

void RobotStateInputs::addPosition(const session::StagePositionRecord& r) {
  if (r.source == source_) positions_.push_back(r);
}
void RobotStateInputs::addCommand(const session::MotionCommandRecord& r) {
  if (r.command_id > 0) commands_.push_back(r);
}
void RobotStateInputs::addReply(const session::VxmReplyRecord& r) {
  if (r.command_id > 0) replies_.push_back(r);
}
void RobotStateInputs::addFault(const session::FaultRecord& r) {
  if (r.source == "robot_state") faults_.push_back(r);
}

control::RobotState RobotStateInputs::at(double t_s, std::uint64_t navigator_last_issued) {
  for (; pos_i_ < positions_.size() && positions_[pos_i_].t_s <= t_s; ++pos_i_) {
    const auto& p = positions_[pos_i_];
    position_ = {pz(p.travel_mm), pz(p.twist_deg), pz(p.knob_deg)};
  }
  // A command decided at t_s is the output of the step at t_s, not one of its inputs.
  for (; cmd_i_ < commands_.size() && commands_[cmd_i_].t_s < t_s; ++cmd_i_) {
    issued_ = std::max(issued_, static_cast<std::uint64_t>(commands_[cmd_i_].command_id));
  }
  for (; reply_i_ < replies_.size() && replies_[reply_i_].t_s <= t_s; ++reply_i_) {
    completed_ = std::max(completed_, static_cast<std::uint64_t>(replies_[reply_i_].command_id));
  }
  for (; fault_i_ < faults_.size() && faults_[fault_i_].t_s <= t_s; ++fault_i_) {
    fault_ = faults_[fault_i_].code == "fault";
    fault_reason_ = fault_ ? faults_[fault_i_].message : std::string();
  }
  control::RobotState r;
  r.timestamp_s = pz(t_s);
  r.position = position_;
  r.busy = issued_ > completed_;
  r.completed_command_id = r.busy ? completed_ : std::max(completed_, navigator_last_issued);
  r.fault = fault_;
  r.fault_reason = fault_reason_;
  return r;
}

// ---- decisions --------------------------------------------------------------------------------

session::MotionCommandRecord motionCommandRecord(const control::MotionCommand& cmd, double t_s, const std::string& program) {
  session::MotionCommandRecord r;
  r.t_s = t_s;
  if (cmd.kind == control::MotionCommand::Kind::Move) {
    r.command_id = static_cast<std::int64_t>(cmd.id);
    r.travel_mm = cmd.target.travel_mm;
    r.twist_deg = cmd.target.twist_deg;
    r.knob_deg = cmd.target.knob_deg;
    r.program = program;
  } else {
    r.command_id = 0;
    r.travel_mm = r.twist_deg = r.knob_deg = kNaN;
    r.program = program.empty() ? (cmd.halt_kind == control::HaltKind::Kill ? "K" : "D") : program;
  }
  return r;
}

// ---- the cycle ----------------------------------------------------------------------------------

NavigationCycle::NavigationCycle(const config::AppConfig& cfg, control::ControllerKind kind,
                                 const model::CalibrationVectors& calibration)
    : catheter_(cfg.catheter),
      params_(navigatorParamsFrom(cfg, kind)),
      core_(params_, cfg.catheter, cfg.robot, calibration) {}

void NavigationCycle::request(const NavRequest& r) {
  core_.request(r);
  // The navigator takes a goal only in automatic mode (it says so in its message otherwise).
  if (r.kind == NavRequest::Kind::SetMode && r.mode != control::NavMode::Automatic) goal_.reset();
  if (r.kind == NavRequest::Kind::AutomaticGoal && core_.mode() == control::NavMode::Automatic) goal_ = r.automatic;
}

control::MotionCommand NavigationCycle::step(const control::TrackerFrame& frame, const control::RobotState& robot, double now_s) {
  CycleOutput out = cycle(frame, robot, now_s);
  last_cycle_ = out.cycle;
  have_last_ = true;
  return out.command;
}

CycleOutput NavigationCycle::cycle(const control::TrackerFrame& frame, const control::RobotState& robot, double now_s) {
  CycleOutput out;
  out.command = core_.step(frame, robot, now_s);
  if (out.command.kind == control::MotionCommand::Kind::Move) last_issued_ = out.command.id;

  session::ControlCycleRecord& rec = out.cycle;
  rec.t_s = now_s;
  rec.frame_number = frame.frame_number;
  estimate(frame, rec);
  const control::NavStatus& st = core_.navigator().status();
  rec.delta_q_d = st.delta_q_d;
  const bool model_task = st.task == control::NavTask::Automatic || st.task == control::NavTask::Assisted;
  rec.p_d_o1_mm = model_task && st.estimate_valid && control::navStateAllowsMotion(st.state) ? st.goal_F : kNaN3;
  target(now_s, rec);

  const std::string state = control::navStateName(st.state);
  if (state != last_state_ || st.message != last_message_) {
    out.state_changed = true;
    last_state_ = state;
    last_message_ = st.message;
  }
  return out;
}

void NavigationCycle::estimate(const control::TrackerFrame& frame, session::ControlCycleRecord& rec) {
  rec.o1_mm = rec.o4_mm = rec.o6_mm = kNaN3;
  rec.q_a = rec.delta_q_a = kNaN3;
  rec.tip_measured_o1_mm = rec.tip_model_o1_mm = kNaN3;
  rec.residual_mm = rec.lambda = rec.chord_measured_mm = rec.chord_model_mm = kNaN;

  // Calibration (Alg 3.3) and the base frame F are the navigator's observer's: this frame was
  // usable exactly when the observer took it.
  const auto latest = core_.navigator().observer().latest();
  if (!latest || latest->t_s != frame.timestamp_s) return;
  if (latest->t_s == last_sample_t_s_) {
    // A cycle woken between frames (the threads step the navigator on a timer too) steps on the
    // same frame again: its row carries that frame's estimate, with no new joint motion.
    if (have_estimate_row_) {
      const session::ControlCycleRecord& e = last_estimate_row_;
      rec.o1_mm = e.o1_mm;
      rec.o4_mm = e.o4_mm;
      rec.o6_mm = e.o6_mm;
      rec.tip_measured_o1_mm = e.tip_measured_o1_mm;
      rec.chord_measured_mm = e.chord_measured_mm;
      rec.q_a = e.q_a;
      rec.residual_mm = e.residual_mm;
      rec.tip_model_o1_mm = e.tip_model_o1_mm;
      rec.chord_model_mm = e.chord_model_mm;
      rec.lambda = e.lambda;
    }
    return;
  }
  last_sample_t_s_ = latest->t_s;
  have_estimate_row_ = false;  // set again once this frame's estimate is complete
  const control::ShaftObservation& obs = latest->observation;
  rec.o1_mm = obs.o1_tracker_mm;
  rec.o4_mm = obs.o4_tracker_mm;
  rec.o6_mm = obs.o6_tracker_mm;
  const Eigen::Vector3d p_a = latest->tip_F;  // (3.13) in F
  rec.tip_measured_o1_mm = p_a;
  rec.chord_measured_mm = latest->o4_F.norm();

  control::JointDeltas d;
  if (have_obs_) d = control::jointDeltas(prev_obs_, obs);  // (3.3)–(3.6)
  if (d.valid) rec.delta_q_a = {d.delta_d1_mm, d.delta_theta2_rad, d.delta_theta3_rad};
  prev_obs_ = obs;
  have_obs_ = true;

  control::JointEstimate r;
  bool global = !have_q_;
  if (!global) {
    r = control::refineJoints(catheter_, p_a, q_, d.valid ? d.delta_theta2_rad : 0.0, d.valid ? d.delta_theta3_rad : 0.0,
                              params_.refine);  // (3.9)
    global = r.status == control::SolverStatus::Failed || r.residual_mm > kRefineGiveUpResidual_mm;
  }
  if (global) r = control::initializeJoints(catheter_, p_a, params_.grid, have_q_ ? &q_ : nullptr);  // (3.8)
  if (r.status == control::SolverStatus::Failed) return;

  // (3.8) cannot tell a bend from its mirror: as the navigator does, the knob's side (through
  // the handle maps) picks the branch, and θ2 stays continuous with the previous estimate.
  model::ShaftJoints q = r.q;
  const double defl_map = model::kHalfPi - core_.navigator().actuationMaps().shaft().theta3_rad;
  const double defl_est = model::kHalfPi - q.theta3_rad;
  if (std::abs(defl_map) > 3.0 * kDegToRad && std::abs(defl_est) > 3.0 * kDegToRad && (defl_map > 0.0) != (defl_est > 0.0)) {
    q = model::mirrorConfiguration(q);
  }
  const double ref = have_q_ ? q_.theta2_rad : 0.0;
  q.theta2_rad = ref + wrapToPi(q.theta2_rad - ref);
  q_ = q;
  have_q_ = true;

  rec.q_a = q.asVector();
  rec.residual_mm = r.residual_mm;
  rec.tip_model_o1_mm = model::tipPosition(catheter_, q);                       // (2.2)
  rec.chord_model_mm = model::chordLength(catheter_.bending_length_mm, q.theta3_rad);  // (2.11)
  rec.lambda = control::dampingFactor(params_.gains.dls, model::positionJacobianDeterminant(catheter_, q));  // (2.19)
  last_estimate_row_ = rec;
  have_estimate_row_ = true;
}

void NavigationCycle::target(double now_s, session::ControlCycleRecord& rec) const {
  rec.target_o1_mm = kNaN3;
  rec.target_distance_mm = kNaN;
  if (!goal_ || core_.mode() != control::NavMode::Automatic) return;
  const control::ShaftObserver& obs = core_.navigator().observer();
  // Filtered over one heart period, as the navigator looks at the target.
  const double heart_s = core_.navigator().status().heart_period_s;
  const double period = heart_s > 0.0 ? heart_s : 60.0 / params_.heart_rate_bpm;
  const control::WindowMean m = obs.mean(now_s - period, now_s);
  if (m.samples == 0) return;
  Eigen::Vector3d target_F;
  if (goal_->source == control::TargetSource::ReferenceSensor) {
    if (m.reference_samples == 0) return;
    target_F = m.reference_F;
  } else {
    target_F = obs.trackerPointInF(goal_->target_tracker_mm);
  }
  rec.target_o1_mm = target_F;
  rec.target_distance_mm = (target_F - m.tip_F).norm();
}

}  // namespace cathnav::app
