#include "cathnav/ui/scenario_panel.hpp"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QSpinBox>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "cathnav/app/navigation_core.hpp"
#include "cathnav/app/session_cycle.hpp"
#include "cathnav/app/virtual_session.hpp"
#include "cathnav/session/recorder.hpp"
#include "cathnav/ui/cath_lab.hpp"
#include "cathnav/ui/console.hpp"

namespace cathnav::ui {

namespace {
/// 0 in a spin box means "the kind's default" (NaN / ≤ 0 in the spec).
double orDefault(double v) { return v == 0.0 ? std::numeric_limits<double>::quiet_NaN() : v; }
double shown(double v) { return std::isfinite(v) ? v : 0.0; }
}  // namespace

ScenarioPanel::ScenarioPanel(Console& console, QWidget* parent) : QWidget(parent), console_(console) {
  using session::ScenarioKind;
  using session::ScenarioProfile;
  auto* layout = new QVBoxLayout(this);
  auto* form = new QFormLayout;
  kind_ = new QComboBox;
  kind_->setObjectName(QStringLiteral("scenarioKind"));
  for (auto k : {ScenarioKind::Twist, ScenarioKind::Deflection, ScenarioKind::Combined, ScenarioKind::Full})
    kind_->addItem(QString::fromLatin1(session::scenarioKindName(k)), static_cast<int>(k));
  profile_ = new QComboBox;
  profile_->setObjectName(QStringLiteral("scenarioProfile"));
  for (auto p : {ScenarioProfile::Linear, ScenarioProfile::Sinusoidal})
    profile_->addItem(QString::fromLatin1(session::scenarioProfileName(p)), static_cast<int>(p));
  reps_ = new QSpinBox;
  reps_->setObjectName(QStringLiteral("scenarioReps"));
  reps_->setRange(1, 100);
  reps_->setValue(2);
  auto dspin = [](const QString& name, double lo, double hi, double v, const QString& suffix) {
    auto* s = new QDoubleSpinBox;
    s->setObjectName(name);
    s->setRange(lo, hi);
    s->setValue(v);
    s->setSuffix(suffix);
    s->setSpecialValueText(tr("kind's default"));  // shown at the minimum, 0
    return s;
  };
  step_ = dspin(QStringLiteral("scenarioStep"), 0.0, 180.0, 0.0, QStringLiteral(" °"));
  twist_amp_ = dspin(QStringLiteral("scenarioTwistAmplitude"), 0.0, 540.0, 0.0, QStringLiteral(" °"));
  knob_amp_ = dspin(QStringLiteral("scenarioKnobAmplitude"), 0.0, 45.0, 0.0, QStringLiteral(" °"));
  travel_amp_ = dspin(QStringLiteral("scenarioTravelAmplitude"), 0.0, 100.0, 0.0, QStringLiteral(" mm"));
  form->addRow(tr("manipulation"), kind_);
  form->addRow(tr("profile"), profile_);
  form->addRow(tr("repetitions"), reps_);
  form->addRow(tr("step (leading axis)"), step_);
  form->addRow(tr("twist amplitude"), twist_amp_);
  form->addRow(tr("knob amplitude"), knob_amp_);
  form->addRow(tr("travel amplitude"), travel_amp_);
  layout->addLayout(form);

  auto* row = new QHBoxLayout;
  run_ = new QPushButton(tr("Run scenario"));
  run_->setObjectName(QStringLiteral("scenarioRun"));
  cancel_ = new QPushButton(tr("Cancel (return to start)"));
  cancel_->setObjectName(QStringLiteral("scenarioCancel"));
  cancel_->setEnabled(false);
  connect(run_, &QPushButton::clicked, this, &ScenarioPanel::run);
  connect(cancel_, &QPushButton::clicked, this, &ScenarioPanel::cancel);
  row->addWidget(run_);
  row->addWidget(cancel_);
  layout->addLayout(row);
  progress_ = new QProgressBar;
  progress_->setObjectName(QStringLiteral("scenarioProgress"));
  progress_->setRange(0, 100);
  progress_->setValue(0);
  status_ = new QLabel(tr("idle — runs in motorized mode from the current pose and returns to it"));
  status_->setObjectName(QStringLiteral("scenarioStatus"));
  status_->setWordWrap(true);
  layout->addWidget(progress_);
  layout->addWidget(status_);
  layout->addStretch(1);
}

session::ScenarioSpec ScenarioPanel::spec() const {
  session::ScenarioSpec s;
  s.kind = static_cast<session::ScenarioKind>(kind_->currentData().toInt());
  s.profile = static_cast<session::ScenarioProfile>(profile_->currentData().toInt());
  s.repetitions = reps_->value();
  s.step = step_->value();  // 0: the kind's default
  s.twist_amplitude_deg = orDefault(twist_amp_->value());
  s.knob_amplitude_deg = orDefault(knob_amp_->value());
  s.travel_amplitude_mm = orDefault(travel_amp_->value());
  return s;
}

void ScenarioPanel::setSpec(const session::ScenarioSpec& s) {
  kind_->setCurrentIndex(kind_->findData(static_cast<int>(s.kind)));
  profile_->setCurrentIndex(profile_->findData(static_cast<int>(s.profile)));
  reps_->setValue(s.repetitions);
  step_->setValue(std::max(0.0, s.step));
  twist_amp_->setValue(shown(s.twist_amplitude_deg));
  knob_amp_->setValue(shown(s.knob_amplitude_deg));
  travel_amp_->setValue(shown(s.travel_amplitude_mm));
}

QString ScenarioPanel::statusText() const { return status_->text(); }

void ScenarioPanel::run() {
  if (running_) return;
  if (!console_.lab().started() || !console_.hasSnapshot()) {
    status_->setText(tr("not connected: press Connect first"));
    return;
  }
  const auto& s = console_.latest();
  if (!s.robot.homed || s.robot.activity != app::RobotActivity::Idle) {
    status_->setText(tr("the robot must be homed and idle to start a scenario"));
    return;
  }
  start_ = s.robot.commanded;
  try {
    const session::ScenarioPlan plan = session::planScenario(spec(), start_, console_.config().robot);
    plan_.clear();
    points_ = plan.points;
    for (const auto& p : plan.points) plan_.push_back(p.pose);
    plan_.push_back(start_);  // the plan ends one step short of the start pose: return to it
    if (!startRecording(plan)) return;
  } catch (const std::exception& e) {
    status_->setText(tr("scenario refused: %1").arg(QString::fromUtf8(e.what())));
    return;
  }
  settling_ = false;
  index_ = 0;
  running_ = true;
  returning_ = false;
  run_->setEnabled(false);
  cancel_->setEnabled(true);
  progress_->setValue(0);
  if (console_.latest().control.nav.mode != control::NavMode::Motorized) console_.setMode(control::NavMode::Motorized);
  submitCurrent();
}

namespace {
std::string num17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
}  // namespace

bool ScenarioPanel::startRecording(const session::ScenarioPlan& plan) {
  // The meta keys of `cathnav-cli scenario` (app/scenario_runner.cpp), so that the analysis
  // treats a console run like any other scenario session.
  const session::ScenarioSpec& s = plan.spec;
  session::SessionInfo info;
  info.software_version = app::kCathNavVersion;
  info.config_text = console_.lab().configText();
  info.calibration_text = app::calibrationText(console_.lab().calibration());
  info.extra["session.kind"] = "scenario";
  info.extra["session.recorded_by"] = "cathnav (console scenario panel)";
  info.extra["navigator.controller"] = "cathnav";
  info.extra["devices"] = console_.lab().description();
  info.extra["scenario.kind"] = session::scenarioKindName(s.kind);
  info.extra["scenario.profile"] = session::scenarioProfileName(s.profile);
  info.extra["scenario.repetitions"] = std::to_string(s.repetitions);
  info.extra["scenario.step"] = num17(s.step);
  info.extra["scenario.steps_per_cycle"] = std::to_string(plan.stepsPerCycle());
  info.extra["scenario.twist_amplitude_deg"] = num17(s.twist_amplitude_deg);
  info.extra["scenario.knob_amplitude_deg"] = num17(s.knob_amplitude_deg);
  info.extra["scenario.travel_amplitude_mm"] = num17(s.travel_amplitude_mm);
  info.extra["scenario.start"] = num17(start_.travel_mm) + "," + num17(start_.twist_deg) + "," + num17(start_.knob_deg);
  try {
    const std::string path = newSessionPath(std::string("scenario-") + session::scenarioKindName(s.kind) + "-" +
                                            session::scenarioProfileName(s.profile));
    recording_ = std::make_shared<session::SessionRecorder>(path, info);
    recording_path_ = path;
  } catch (const std::exception& e) {
    status_->setText(tr("scenario refused: cannot record it: %1").arg(QString::fromUtf8(e.what())));
    return false;
  }
  console_.lab().stack().attachSegmentRecorder(recording_);
  return true;
}

void ScenarioPanel::stopRecording() {
  if (!recording_) return;
  console_.lab().stack().detachSegmentRecorder();
  recording_->close();
  recording_.reset();
}

void ScenarioPanel::submitCurrent() {
  const model::HandlePosition& h = returning_ ? start_ : plan_[index_];
  app::NavRequest r;
  r.kind = app::NavRequest::Kind::MotorizedGoal;
  r.motorized.travel_mm = h.travel_mm;
  r.motorized.twist_deg = h.twist_deg;
  r.motorized.knob_deg = h.knob_deg;
  console_.submit(r);
  submitted_ = true;
  since_submit_.start();
  status_->setText(returning_ ? tr("returning to the start pose")
                              : tr("set point %1 of %2: travel %3 mm, twist %4°, knob %5°")
                                    .arg(index_ + 1)
                                    .arg(plan_.size())
                                    .arg(h.travel_mm, 0, 'f', 1)
                                    .arg(h.twist_deg, 0, 'f', 1)
                                    .arg(h.knob_deg, 0, 'f', 1));
}

void ScenarioPanel::cancel() {
  if (!running_ || returning_) return;
  returning_ = true;
  submitCurrent();
}

bool ScenarioPanel::reached(const app::AppSnapshot& s, const model::HandlePosition& h) const {
  if (s.robot.activity != app::RobotActivity::Idle) return false;
  for (model::Axis a : model::kAllAxes) {
    const double tol = 2.0 * console_.config().robot.axis(a).unitsPerStep() + 1e-9;
    if (std::abs(model::handleValue(s.robot.commanded, a) - model::handleValue(h, a)) > tol) return false;
  }
  return true;
}

void ScenarioPanel::end(bool completed, const QString& why) {
  running_ = false;
  returning_ = false;
  const bool recorded = recording_ != nullptr;
  stopRecording();
  run_->setEnabled(true);
  cancel_->setEnabled(false);
  if (completed) progress_->setValue(100);
  const QString text = recorded ? tr("%1 — recorded to %2").arg(why, QString::fromStdString(recording_path_)) : why;
  status_->setText(text);
  emit finished(completed, text);
}

void ScenarioPanel::onSnapshot(const app::AppSnapshot& s) {
  if (!running_) return;
  const auto st = s.control.nav.state;
  if (st == control::NavState::Stopped || st == control::NavState::Fault || s.control.safety == app::SafetyState::Fault) {
    end(false, tr("scenario ended: %1 (%2)")
                   .arg(QString::fromLatin1(control::navStateName(st)), QString::fromStdString(s.control.safety_reason)));
    return;
  }
  const model::HandlePosition& h = returning_ ? start_ : plan_[index_];
  if (reached(s, h)) {
    // One sample per plan point, a settle time after the set point was reached (the thesis
    // sampled once per step; app/scenario_runner.cpp does the same in virtual time).
    if (!returning_ && index_ < points_.size()) {
      if (!settling_) {
        settling_ = true;
        since_reached_.start();
        return;
      }
      if (since_reached_.elapsed() < static_cast<qint64>(settle_s_ * 1000) || !s.has_frame) return;
      const session::ScenarioPoint& pt = points_[index_];
      console_.lab().stack().record(session::ScenarioStepRecord{console_.lab().clock().now_s(), pt.repetition, pt.step,
                                                                pt.pose.travel_mm, pt.pose.twist_deg, pt.pose.knob_deg});
    }
    settling_ = false;
    if (returning_) {
      end(false, tr("cancelled: back at the start pose"));
      return;
    }
    ++index_;
    progress_->setValue(static_cast<int>(100 * index_ / plan_.size()));
    if (index_ >= plan_.size()) {
      end(true, tr("scenario complete: %1 set points, back at the start pose").arg(plan_.size()));
      return;
    }
    submitCurrent();
    return;
  }
  if (submitted_ && since_submit_.elapsed() > static_cast<qint64>(set_point_timeout_s_ * 1000)) {
    end(false, tr("scenario ended: set point not reached within %1 s").arg(set_point_timeout_s_, 0, 'f', 0));
  }
}

}  // namespace cathnav::ui
