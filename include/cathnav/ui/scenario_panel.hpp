#pragma once
// Scenarios panel (§3.5.5 "VXM Interface", chapter 4): pick the manipulation, the profile, the
// repetitions and the step; Run steps the live robot through the session layer's plan
// (session/scenario_plan.hpp, the same plan `cathnav-cli scenario` runs in virtual time) as
// motorized set points, with a progress bar, and returns to the start pose; Cancel sends the
// robot straight back to it. A STOP, a fault or a set point not reached in time ends the run
// with the reason. (Recording the run as a session is the CLI's; the console does not record.)
#include <QElapsedTimer>
#include <QWidget>

#include <memory>
#include <string>
#include <vector>

#include "cathnav/app/control_status.hpp"
#include "cathnav/session/scenario_plan.hpp"

namespace cathnav::session {
class SessionRecorder;
}

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QSpinBox;

namespace cathnav::ui {

class Console;

class ScenarioPanel : public QWidget {
  Q_OBJECT
 public:
  explicit ScenarioPanel(Console& console, QWidget* parent = nullptr);

  bool running() const { return running_; }
  int setPointCount() const { return static_cast<int>(plan_.size()); }
  int setPointsDone() const { return static_cast<int>(index_); }
  QString statusText() const;
  session::ScenarioSpec spec() const;
  /// The session file of the last run (empty before the first).
  const std::string& recordingPath() const { return recording_path_; }

 public slots:
  void run();
  void cancel();
  void onSnapshot(const cathnav::app::AppSnapshot& s);
  void setSpec(const cathnav::session::ScenarioSpec& spec);

 signals:
  void finished(bool completed, const QString& why);

 private:
  void submitCurrent();
  /// The scenario's own session file (the one `cathnav-cli analyze` reads), attached to the
  /// stack for the run; false with the reason in the status line when it cannot be created.
  bool startRecording(const session::ScenarioPlan& plan);
  void stopRecording();
  void end(bool completed, const QString& why);
  bool reached(const app::AppSnapshot& s, const model::HandlePosition& h) const;

  Console& console_;
  QComboBox* kind_ = nullptr;
  QComboBox* profile_ = nullptr;
  QSpinBox* reps_ = nullptr;
  QDoubleSpinBox* step_ = nullptr;
  QDoubleSpinBox* twist_amp_ = nullptr;
  QDoubleSpinBox* knob_amp_ = nullptr;
  QDoubleSpinBox* travel_amp_ = nullptr;
  QPushButton* run_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QLabel* status_ = nullptr;

  std::vector<model::HandlePosition> plan_;  ///< the plan's poses, then the start pose
  std::vector<session::ScenarioPoint> points_;  ///< the plan's samples (repetition, step, pose)
  std::shared_ptr<session::SessionRecorder> recording_;
  std::string recording_path_;
  bool settling_ = false;      ///< reached; waiting settle_s_ before the sample
  QElapsedTimer since_reached_;
  double settle_s_ = 0.1;      ///< from "set point reached" to the sample (a few tracker frames)
  model::HandlePosition start_;
  std::size_t index_ = 0;
  bool running_ = false;
  bool returning_ = false;
  bool submitted_ = false;
  QElapsedTimer since_submit_;
  double set_point_timeout_s_ = 30.0;
};

}  // namespace cathnav::ui
