#include "cathnav/app/replay.hpp"

#include "cathnav/app/safety_checks.hpp"
#include "cathnav/common/text_format.hpp"

#include <algorithm>
#include <optional>
#include <limits>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include "cathnav/app/nav_bench.hpp"
#include "cathnav/app/session_cycle.hpp"
#include "cathnav/config/app_config.hpp"
#include "cathnav/session/reader.hpp"

namespace cathnav::app {
namespace {

/// A decision of either side, in the terms a motion_commands row can hold.
struct Decision {
  bool move = false;
  char halt = '?';             ///< 'K' or 'D' for a halt
  std::int64_t id = 0;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
};

Decision fromRow(const session::MotionCommandRecord& r) {
  Decision d;
  d.move = r.command_id > 0;
  d.id = r.command_id;
  if (d.move) {
    d.target = {r.travel_mm, r.twist_deg, r.knob_deg};
  } else {
    d.halt = r.program == "K" || r.program == "D" ? r.program[0] : '?';
  }
  return d;
}

Decision fromCommand(const control::MotionCommand& c) {
  Decision d;
  d.move = c.kind == control::MotionCommand::Kind::Move;
  d.id = static_cast<std::int64_t>(c.id);
  if (d.move) {
    // The same round trip as a recorded row (a −0.0 target would come back as 0).
    d.target = {c.target.travel_mm + 0.0, c.target.twist_deg + 0.0, c.target.knob_deg + 0.0};
  } else {
    d.halt = c.halt_kind == control::HaltKind::Kill ? 'K' : 'D';
  }
  return d;
}

// Ids are not compared: a replay with another configuration numbers its moves its own way.
bool same(const Decision& a, const Decision& b) {
  if (a.move != b.move) return false;
  if (!a.move) return a.halt == b.halt;
  return a.target.x() == b.target.x() && a.target.y() == b.target.y() && a.target.z() == b.target.z();
}

std::string describe(const std::vector<Decision>& ds) {
  if (ds.empty()) return "none";
  std::string s;
  for (const Decision& d : ds) {
    if (!s.empty()) s += "; ";
    if (d.move) {
      s += "move #" + std::to_string(d.id) + " travel=" + formatNumber(d.target.x(), "%.10g") + " twist=" + formatNumber(d.target.y(), "%.10g") +
           " knob=" + formatNumber(d.target.z(), "%.10g");
    } else {
      s += std::string("halt ") + d.halt;
    }
  }
  return s;
}

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() > tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

bool sameValue(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

/// Calls f(column name, recorded, replayed) for every number of a control_cycles row.
template <class F>
void forEachField(const session::ControlCycleRecord& a, const session::ControlCycleRecord& b, F f) {
  auto v3 = [&](const char* p, const char* x, const char* y, const char* z, const char* unit, const Eigen::Vector3d& va,
                const Eigen::Vector3d& vb) {
    f(std::string(p) + x + unit, va.x(), vb.x());
    f(std::string(p) + y + unit, va.y(), vb.y());
    f(std::string(p) + z + unit, va.z(), vb.z());
  };
  f("frame_number", static_cast<double>(a.frame_number), static_cast<double>(b.frame_number));
  v3("o1_", "x", "y", "z", "_mm", a.o1_mm, b.o1_mm);
  v3("o4_", "x", "y", "z", "_mm", a.o4_mm, b.o4_mm);
  v3("o6_", "x", "y", "z", "_mm", a.o6_mm, b.o6_mm);
  f("qa_d1_mm", a.q_a.x(), b.q_a.x());
  f("qa_theta2_rad", a.q_a.y(), b.q_a.y());
  f("qa_theta3_rad", a.q_a.z(), b.q_a.z());
  f("residual_mm", a.residual_mm, b.residual_mm);
  f("dqd_d1_mm", a.delta_q_d.x(), b.delta_q_d.x());
  f("dqd_theta2_rad", a.delta_q_d.y(), b.delta_q_d.y());
  f("dqd_theta3_rad", a.delta_q_d.z(), b.delta_q_d.z());
  f("dqa_d1_mm", a.delta_q_a.x(), b.delta_q_a.x());
  f("dqa_theta2_rad", a.delta_q_a.y(), b.delta_q_a.y());
  f("dqa_theta3_rad", a.delta_q_a.z(), b.delta_q_a.z());
  f("lambda", a.lambda, b.lambda);
  v3("pd_", "x", "y", "z", "_mm", a.p_d_o1_mm, b.p_d_o1_mm);
  v3("tip_meas_", "x", "y", "z", "_mm", a.tip_measured_o1_mm, b.tip_measured_o1_mm);
  v3("tip_model_", "x", "y", "z", "_mm", a.tip_model_o1_mm, b.tip_model_o1_mm);
  f("chord_measured_mm", a.chord_measured_mm, b.chord_measured_mm);
  f("chord_model_mm", a.chord_model_mm, b.chord_model_mm);
  v3("target_", "x", "y", "z", "_mm", a.target_o1_mm, b.target_o1_mm);
  f("target_distance_mm", a.target_distance_mm, b.target_distance_mm);
}

template <class T>
void sortByTime(std::vector<T>& v) {
  std::stable_sort(v.begin(), v.end(), [](const T& a, const T& b) { return a.t_s < b.t_s; });
}

control::ControllerKind controllerFromName(const std::string& name, const std::string& path) {
  if (name.empty() || name == "cathnav") return control::ControllerKind::CathNav;
  if (name == "baseline") return control::ControllerKind::Baseline;
  throw session::SessionError("session '" + path + "': unknown navigator.controller '" + name + "'");
}

}  // namespace

ReplayReport replaySession(const std::string& path, const ReplayOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  ReplayReport rep;
  rep.path = path;
  rep.recorded_config = !o.config_text.has_value();

  const session::SessionReader reader(path);
  const std::map<std::string, std::string> meta = reader.meta();
  auto metaOr = [&](const std::string& k) {
    const auto it = meta.find(k);
    return it == meta.end() ? std::string() : it->second;
  };
  const std::string config_text = o.config_text ? *o.config_text : metaOr("config_text");
  if (config_text.empty()) {
    throw session::SessionError("session '" + path + "' holds no configuration (meta.config_text); give one with --config FILE");
  }
  config::TomlReader toml =
      config::TomlReader::fromString(config_text, o.config_text ? o.config_name : path + " (meta.config_text)");
  const config::AppConfig cfg = config::appConfigFromToml(toml);
  const control::ControllerKind kind = o.controller.value_or(controllerFromName(metaOr("navigator.controller"), path));
  rep.controller = control::controllerKindName(kind);
  const std::string calibration_text = metaOr("calibration_text");
  const model::CalibrationVectors calibration =
      calibration_text.empty() ? calibrationFrom(cfg) : parseCalibrationText(calibration_text, path + " (meta.calibration_text)");

  std::vector<session::TrackerFrameRecord> frames = reader.trackerFrames();
  std::vector<session::ControlCycleRecord> cycles = reader.controlCycles();
  std::vector<session::MotionCommandRecord> commands = reader.motionCommands();
  std::vector<session::VxmReplyRecord> replies = reader.vxmReplies();
  std::vector<session::StagePositionRecord> stages = reader.stagePositions();
  std::vector<session::UserActionRecord> actions = reader.userActions();
  std::vector<session::FaultRecord> faults = reader.faults();
  const std::vector<session::NavigatorStateRecord> states = reader.navigatorStates();
  sortByTime(commands);
  sortByTime(replies);
  sortByTime(stages);
  sortByTime(actions);
  sortByTime(faults);

  auto hasSource = [&](const char* s) {
    return std::any_of(stages.begin(), stages.end(), [&](const session::StagePositionRecord& r) { return r.source == s; });
  };
  rep.position_source = hasSource("robot_state") ? "robot_state" : hasSource("encoder") ? "encoder" : "vxm";
  rep.exact_inputs = rep.position_source == "robot_state" && !cycles.empty();
  RobotStateInputs inputs(rep.position_source);
  for (const auto& r : stages) inputs.addPosition(r);
  for (const auto& r : commands) inputs.addCommand(r);
  // The threads record, per cycle, which move the navigator was told had ended (source
  // "robot_state"); where those rows exist they are the navigator's input, not the VXM's replies.
  const bool retired_rows = std::any_of(replies.begin(), replies.end(),
                                        [](const session::VxmReplyRecord& r) { return r.controller == "robot_state"; });
  for (const auto& r : replies) {
    if (!retired_rows || r.controller == "robot_state") inputs.addReply(r);
  }
  for (const auto& r : faults) inputs.addFault(r);

  // The cycles to run: the recorded ones, or one per tracker frame.
  struct Slot {
    double t_s;
    std::int64_t frame_number;
    const session::ControlCycleRecord* recorded;
  };
  std::vector<Slot> slots;
  if (!cycles.empty()) {
    for (const auto& c : cycles) slots.push_back({c.t_s, c.frame_number, &c});
  } else {
    for (const auto& f : frames) slots.push_back({f.t_s, f.frame_number, nullptr});
  }

  // Sessions recorded by the threads: the frames the navigator got were judged by the frame
  // watchdog (R4); a stale one reached it without valid poses. The same watchdog over the
  // recorded frames gives the same judgement (session_cycle.hpp).
  std::optional<FrameWatchdog> watchdog;
  if (const std::string period = metaOr(kMetaFrameWatchdogPeriod); !period.empty()) {
    try {
      watchdog.emplace(std::stod(period));
      const std::string armed = metaOr(kMetaFrameWatchdogArmed);
      watchdog->arm(armed.empty() ? -std::numeric_limits<double>::infinity() : std::stod(armed));
    } catch (const std::exception& e) {
      throw session::SessionError("session '" + path + "': unreadable meta " + kMetaFrameWatchdogPeriod + " / " +
                                  kMetaFrameWatchdogArmed + " ('" + period + "'): " + e.what());
    }
  }

  NavigationCycle nav(cfg, kind, calibration);
  // The calls on the navigator. Sessions recorded by the threads hold every call the control
  // loop made (navigator.*), some after the step of their cycle; the operator's own rows there
  // include requests that were refused and miss the pauses and faults that stopped the navigator.
  // Other sessions (the cycle path, older recordings) hold only the operator's rows, each applied
  // before the step of its cycle.
  // (A segment copied from the threads' records from its start has the rows but not the meta.)
  const bool navigator_rows =
      metaOr(kMetaNavigatorCalls) == "1" || std::any_of(actions.begin(), actions.end(), [](const session::UserActionRecord& a) {
        return a.action.rfind("navigator.", 0) == 0;
      });
  const std::string after_suffix = SessionAction::kAfterStepSuffix;
  std::vector<const session::UserActionRecord*> before_step, after_step;
  for (const auto& a : actions) (navigator_rows && endsWith(a.action, after_suffix) ? after_step : before_step).push_back(&a);
  auto applyCall = [&](const session::UserActionRecord& a) {
    std::string name = a.action;
    if (endsWith(name, after_suffix)) name.resize(name.size() - after_suffix.size());
    const bool request = navigator_rows ? name == SessionAction::kNavigatorRequest : name == SessionAction::kNavRequest;
    const bool stop = navigator_rows ? name == SessionAction::kNavigatorStop : name == SessionAction::kStop;
    const bool ack = navigator_rows ? name == SessionAction::kNavigatorAcknowledge : name == SessionAction::kAcknowledge;
    if (request) {
      try {
        nav.request(decodeNavRequest(a.detail));
      } catch (const std::invalid_argument& e) {
        if (rep.unreadable_requests++ == 0) rep.first_unreadable_request = e.what();
      }
    } else if (stop) {
      nav.stop();
    } else if (ack) {
      nav.acknowledge();
    }
  };
  std::unordered_map<std::int64_t, std::size_t> frame_index;  // frame number → latest row so far
  std::size_t fi = 0, ai = 0, bi = 0, ci = 0;
  std::vector<Decision> recorded_moves, replayed_moves;
  std::vector<session::NavigatorStateRecord> replayed_states;
  std::optional<std::pair<std::string, std::string>> last_state;  // state name, message
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const Slot& slot = slots[i];
    for (; fi < frames.size() && frames[fi].t_s <= slot.t_s; ++fi) frame_index[frames[fi].frame_number] = fi;
    const auto it = frame_index.find(slot.frame_number);
    control::TrackerFrame frame = it != frame_index.end() ? navigatorFrame(frames[it->second]) : control::TrackerFrame{};
    if (watchdog && it != frame_index.end()) {
      watchdog->onFrame(static_cast<std::uint32_t>(frames[it->second].frame_number), frames[it->second].t_s);
      if (watchdog->stale(slot.t_s)) {
        for (auto& sensor : frame.sensors) sensor.valid = false;
      }
    }

    for (; ai < before_step.size() && before_step[ai]->t_s <= slot.t_s; ++ai) applyCall(*before_step[ai]);
    const control::RobotState robot = inputs.at(slot.t_s, nav.lastIssuedId());
    const CycleOutput out = nav.cycle(frame, robot, slot.t_s);
    for (; bi < after_step.size() && after_step[bi]->t_s <= slot.t_s; ++bi) applyCall(*after_step[bi]);

    // Decisions: the recorded rows from this cycle's time up to the next cycle's.
    std::vector<Decision> rec_d, rep_d;
    const bool last = i + 1 == slots.size();
    for (; ci < commands.size() && (last || commands[ci].t_s < slots[i + 1].t_s); ++ci) rec_d.push_back(fromRow(commands[ci]));
    if (out.command.kind != control::MotionCommand::Kind::None) rep_d.push_back(fromCommand(out.command));
    bool equal = rec_d.size() == rep_d.size();
    for (std::size_t k = 0; equal && k < rec_d.size(); ++k) equal = same(rec_d[k], rep_d[k]);
    if (!equal) {
      ++rep.differing_decisions;
      if (!rep.first_difference) rep.first_difference = DecisionDifference{slot.t_s, slot.frame_number, describe(rec_d), describe(rep_d)};
    }
    for (const Decision& d : rec_d) {
      ++rep.recorded_decisions;
      if (d.move) recorded_moves.push_back(d);
    }
    for (const Decision& d : rep_d) {
      ++rep.replayed_decisions;
      if (d.move) replayed_moves.push_back(d);
    }

    if (slot.recorded) {
      ++rep.compared_cycle_rows;
      bool differs = false;
      forEachField(*slot.recorded, out.cycle, [&](const std::string& name, double a, double b) {
        if (sameValue(a, b)) return;
        differs = true;
        if (!rep.first_cycle_difference) rep.first_cycle_difference = CycleDifference{slot.t_s, name, a, b};
      });
      if (differs) ++rep.differing_cycle_rows;
      for (int j = 0; j < 3; ++j) {
        const double dq = std::abs(slot.recorded->q_a(j) - out.cycle.q_a(j));
        if (std::isfinite(dq)) rep.max_q_a_difference(j) = std::max(rep.max_q_a_difference(j), dq);
        const double dd = std::abs(slot.recorded->delta_q_d(j) - out.cycle.delta_q_d(j));
        if (std::isfinite(dd)) rep.max_delta_q_d_difference(j) = std::max(rep.max_delta_q_d_difference(j), dd);
      }
    }
    // The state after the cycle's calls, as the threads record it (a call after the step, such as
    // a stop for a move the robot would not make, is part of the cycle's outcome).
    {
      const control::NavStatus& st = nav.navigator().status();
      const std::string state = control::navStateName(st.state);
      if (!last_state || last_state->first != state || last_state->second != st.message) {
        replayed_states.push_back({slot.t_s, state, st.message});
        last_state = std::make_pair(state, st.message);
      }
    }
  }
  // Recorded decisions after the last cycle (none for a session recorded by the cycle path).
  for (; ci < commands.size(); ++ci) {
    ++rep.recorded_decisions;
    ++rep.differing_decisions;
  }

  rep.cycles = slots.size();
  if (!slots.empty()) rep.session_duration_s = slots.back().t_s - slots.front().t_s;
  rep.recorded_moves = recorded_moves.size();
  rep.replayed_moves = replayed_moves.size();
  rep.paired_moves = std::min(recorded_moves.size(), replayed_moves.size());
  for (std::size_t k = 0; k < rep.paired_moves; ++k) {
    for (int j = 0; j < 3; ++j) {
      const double d = std::abs(recorded_moves[k].target(j) - replayed_moves[k].target(j));
      rep.max_target_difference[static_cast<std::size_t>(j)] = std::max(rep.max_target_difference[static_cast<std::size_t>(j)], d);
    }
  }
  rep.recorded_states = states.size();
  rep.replayed_states = replayed_states.size();
  const std::size_t n_states = std::min(states.size(), replayed_states.size());
  for (std::size_t k = 0; k < n_states; ++k) {
    const auto& a = states[k];
    const auto& b = replayed_states[k];
    if (a.state != b.state || a.message != b.message || (rep.exact_inputs && a.t_s != b.t_s)) ++rep.differing_states;
  }
  rep.differing_states += std::max(states.size(), replayed_states.size()) - n_states;
  rep.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return rep;
}

}  // namespace cathnav::app
