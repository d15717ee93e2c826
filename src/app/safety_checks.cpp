#include "cathnav/app/safety_checks.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cathnav::app {

const char* sensorRoleName(SensorRole role) {
  switch (role) {
    case SensorRole::Base: return "base sensor";
    case SensorRole::Tip: return "tip sensor";
    case SensorRole::Reference: return "reference sensor";
  }
  return "?";
}

const char* sensorStatusName(SensorStatus status) {
  switch (status) {
    case SensorStatus::Ok: return "OK";
    case SensorStatus::Missing: return "MISSING";
    case SensorStatus::OutOfVolume: return "out of volume";
    case SensorStatus::PartiallyOutOfVolume: return "partially out of volume";
    case SensorStatus::Disturbed: return "disturbed";
    case SensorStatus::NotConnected: return "not connected";
  }
  return "?";
}

// ---- FrameWatchdog ----------------------------------------------------------------------------

FrameWatchdog::FrameWatchdog(double stale_after_s) : stale_after_s_(stale_after_s) {
  if (!(stale_after_s_ > 0.0)) throw std::invalid_argument("FrameWatchdog: the stale period must be > 0 s");
}

void FrameWatchdog::arm(double now_s) {
  last_fresh_s_ = now_s;
  have_frame_ = false;
}

bool FrameWatchdog::onFrame(std::uint32_t frame_number, double received_s) {
  bool fresh = true;
  if (have_frame_) {
    // Modular difference: the 32-bit counter may wrap; a "difference" in the upper half is a
    // step backwards (the tracker was re-initialised), which is new data but out of order.
    const std::uint32_t diff = frame_number - last_frame_;
    if (diff == 0) {
      fresh = false;
      ++repeated_;
    } else if (diff >= 0x80000000u) {
      ++backward_;
    } else {
      skipped_ += diff - 1;
    }
  }
  if (!fresh) return false;
  have_frame_ = true;
  last_frame_ = frame_number;
  // A host timestamp that went backwards must not extend the freshness window into the past
  // nor shorten it: keep the later of the two.
  if (received_s > last_fresh_s_) last_fresh_s_ = received_s;
  return true;
}

bool FrameWatchdog::stale(double now_s) const { return now_s - last_fresh_s_ > stale_after_s_; }

double FrameWatchdog::sinceFresh_s(double now_s) const { return now_s - last_fresh_s_; }

// ---- TrackingQualityMonitor -------------------------------------------------------------------

const char* qualityLevelName(QualityLevel q) {
  switch (q) {
    case QualityLevel::Good: return "good";
    case QualityLevel::Slow: return "slow";
    case QualityLevel::Stop: return "stop";
    case QualityLevel::NotTracked: return "not tracked";
  }
  return "?";
}

TrackingQualityMonitor::TrackingQualityMonitor(QualityThresholds thresholds) : thresholds_(thresholds) {
  const auto& t = thresholds_;
  if (!(t.rms_slow >= 0.0) || !(t.rms_stop >= t.rms_slow) || !(t.degraded_stop_after_s > 0.0) ||
      !(t.slow_speed_fraction > 0.0 && t.slow_speed_fraction <= 1.0) || !(t.not_tracked_after_s >= 0.0)) {
    throw std::invalid_argument("TrackingQualityMonitor: need 0 ≤ rms_slow ≤ rms_stop, degraded_stop_after_s > 0, "
                                "0 < slow_speed_fraction ≤ 1, not_tracked_after_s ≥ 0");
  }
}

void TrackingQualityMonitor::reset() {
  degraded_since_s_.fill(std::nullopt);
  untracked_since_s_.fill(std::nullopt);
}

QualityVerdict TrackingQualityMonitor::evaluate(const PoseFrame& frame, const std::array<bool, kSensorRoleCount>& required,
                                                double now_s) {
  QualityVerdict worst;
  auto consider = [&](QualityLevel level, SensorRole role, std::string reason) {
    if (static_cast<int>(level) <= static_cast<int>(worst.level)) return;
    worst.level = level;
    worst.worst_sensor = role;
    worst.reason = std::move(reason);
  };
  for (SensorRole role : kAllSensorRoles) {
    const int i = static_cast<int>(role);
    const SensorReading& s = frame.sensor(role);
    if (!required[i]) {
      degraded_since_s_[i].reset();
      untracked_since_s_[i].reset();
      continue;
    }
    const std::string who = sensorRoleName(role);
    if (!s.hasPose()) {
      degraded_since_s_[i].reset();
      if (!untracked_since_s_[i]) untracked_since_s_[i] = now_s;
      if (now_s - *untracked_since_s_[i] >= thresholds_.not_tracked_after_s) {
        consider(QualityLevel::NotTracked, role, who + " " + sensorStatusName(s.status) + ": motion paused until it is tracked again");
      }
      continue;
    }
    untracked_since_s_[i].reset();
    const bool degraded = s.status == SensorStatus::PartiallyOutOfVolume || s.status == SensorStatus::Disturbed;
    if (degraded) {
      if (!degraded_since_s_[i]) degraded_since_s_[i] = now_s;
      const double for_s = now_s - *degraded_since_s_[i];
      std::ostringstream os;
      os.precision(2);
      os << std::fixed;
      if (for_s >= thresholds_.degraded_stop_after_s) {
        os << who << " " << sensorStatusName(s.status) << " for " << for_s << " s: stopped";
        consider(QualityLevel::Stop, role, os.str());
      } else {
        os << who << " " << sensorStatusName(s.status) << ": slowed";
        consider(QualityLevel::Slow, role, os.str());
      }
    } else {
      degraded_since_s_[i].reset();
    }
    if (std::isfinite(s.rms_error)) {
      std::ostringstream os;
      os.precision(3);
      if (s.rms_error > thresholds_.rms_stop) {
        os << who << " RMS error " << s.rms_error << " above the stop threshold " << thresholds_.rms_stop << ": stopped";
        consider(QualityLevel::Stop, role, os.str());
      } else if (s.rms_error > thresholds_.rms_slow) {
        os << who << " RMS error " << s.rms_error << " above the slow threshold " << thresholds_.rms_slow << ": slowed";
        consider(QualityLevel::Slow, role, os.str());
      }
    }
  }
  switch (worst.level) {
    case QualityLevel::Good: worst.speed_scale = 1.0; break;
    case QualityLevel::Slow: worst.speed_scale = thresholds_.slow_speed_fraction; break;
    case QualityLevel::Stop:
    case QualityLevel::NotTracked: worst.speed_scale = 0.0; break;
  }
  return worst;
}

// ---- completion deadline ---------------------------------------------------------------------

double completionDeadline_s(double start_s, double expected_duration_s, double margin_s, double margin_fraction) {
  if (!(expected_duration_s >= 0.0) || !(margin_s >= 0.0) || !(margin_fraction >= 0.0)) {
    throw std::invalid_argument("completionDeadline_s: durations and margins must be ≥ 0");
  }
  return start_s + expected_duration_s * (1.0 + margin_fraction) + margin_s;
}

// ---- FollowingErrorCheck ---------------------------------------------------------------------

FollowingErrorCheck::FollowingErrorCheck(std::array<double, 3> distance_units, double latency_s)
    : distance_(distance_units), latency_s_(latency_s) {
  for (double d : distance_) {
    if (!(d > 0.0)) throw std::invalid_argument("FollowingErrorCheck: every axis distance must be > 0");
  }
  if (!(latency_s_ >= 0.0)) throw std::invalid_argument("FollowingErrorCheck: latency must be ≥ 0 s");
}

void FollowingErrorCheck::reset() { above_since_s_.fill(std::nullopt); }

std::optional<FollowingErrorTrip> FollowingErrorCheck::update(double now_s, const model::HandlePosition& commanded,
                                                              const model::HandlePosition& encoder,
                                                              const std::array<bool, 3>& valid) {
  std::optional<FollowingErrorTrip> trip;
  for (model::Axis a : model::kAllAxes) {
    const int i = static_cast<int>(a);
    if (!valid[i]) continue;  // no fresh pair: neither start nor clear the timer
    const double err = model::handleValue(commanded, a) - model::handleValue(encoder, a);
    if (!(std::abs(err) > distance_[i])) {
      above_since_s_[i].reset();
      continue;
    }
    if (!above_since_s_[i]) above_since_s_[i] = now_s;
    const double dur = now_s - *above_since_s_[i];
    if (dur > latency_s_ && !trip) trip = FollowingErrorTrip{a, err, dur};
  }
  return trip;
}

// ---- TipAgreementCheck -----------------------------------------------------------------------

const char* tipAgreementName(TipAgreement t) {
  switch (t) {
    case TipAgreement::Agree: return "agree";
    case TipAgreement::Hold: return "hold";
    case TipAgreement::Fault: return "fault";
  }
  return "?";
}

TipAgreementCheck::TipAgreementCheck(double distance_mm, double fault_after_s)
    : distance_mm_(distance_mm), fault_after_s_(fault_after_s) {
  if (!(distance_mm_ > 0.0) || !(fault_after_s_ >= 0.0)) {
    throw std::invalid_argument("TipAgreementCheck: distance must be > 0 mm and the fault delay ≥ 0 s");
  }
}

void TipAgreementCheck::reset() {
  apart_since_s_.reset();
  last_distance_mm_ = 0.0;
}

TipAgreement TipAgreementCheck::update(double now_s, const Eigen::Vector3d& tracked_mm, const Eigen::Vector3d& predicted_mm) {
  last_distance_mm_ = (tracked_mm - predicted_mm).norm();
  // A non-finite prediction or measurement is a disagreement, never silently "within bounds".
  if (std::isfinite(last_distance_mm_) && last_distance_mm_ <= distance_mm_) {
    apart_since_s_.reset();
    return TipAgreement::Agree;
  }
  if (!apart_since_s_) apart_since_s_ = now_s;
  return now_s - *apart_since_s_ > fault_after_s_ ? TipAgreement::Fault : TipAgreement::Hold;
}

// ---- ControlTimingMonitor -------------------------------------------------------------------

ControlTimingMonitor::ControlTimingMonitor(double nominal_period_s, double fault_factor, double window_s)
    : nominal_s_(nominal_period_s), factor_(fault_factor) {
  if (!(nominal_s_ > 0.0) || !std::isfinite(nominal_s_) || !(factor_ > 1.0) || !std::isfinite(factor_) ||
      !(window_s >= 2.0 * nominal_s_) || !std::isfinite(window_s)) {
    throw std::invalid_argument(
        "ControlTimingMonitor: the nominal period must be > 0 s, the fault factor > 1 and the window at least two periods");
  }
  // window_s / nominal periods, plus one start time to span them.
  const auto periods = static_cast<std::size_t>(std::lround(window_s / nominal_s_));
  times_.assign(periods + 1, 0.0);
}

void ControlTimingMonitor::reset() {
  next_ = 0;
  count_ = 0;
}

double ControlTimingMonitor::averagePeriod_s() const {
  if (count_ < 2) return 0.0;
  const std::size_t n = times_.size();
  const std::size_t newest = (next_ + n - 1) % n;
  const std::size_t oldest = count_ < n ? 0 : next_;
  return (times_[newest] - times_[oldest]) / static_cast<double>(count_ - 1);
}

bool ControlTimingMonitor::onCycle(double now_s) {
  times_[next_] = now_s;
  next_ = (next_ + 1) % times_.size();
  if (count_ < times_.size()) ++count_;
  // Judged only over a full window: the first slow cycles after a start or a reset are the
  // frame watchdog's and the overrun warning's to report, not an average's.
  return count_ == times_.size() && averagePeriod_s() > limit_s();
}

}  // namespace cathnav::app
