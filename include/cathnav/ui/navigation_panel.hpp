#pragma once
// Navigation panel (§3.5.5 "Controller"): the mode (motorized, assisted, automatic), the target
// (the reference coil, typed coordinates, or a click in the 3D view; in the simulator the
// reference coil can be placed on a landmark), Navigate, Resume / Acknowledge / Finish, the
// navigator's state and last message in words, the distance in large type, the progress toward
// the target and the stopwatch of the thesis's experiments. STOP is not here: it lives in the
// always-visible bar of the main window.
#include <QElapsedTimer>
#include <QWidget>

#include "cathnav/app/control_status.hpp"
#include "cathnav/control/nav_modes.hpp"

class QButtonGroup;
class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QProgressBar;
class QPushButton;
class QRadioButton;

namespace cathnav::ui {

class Console;

class NavigationPanel : public QWidget {
  Q_OBJECT
 public:
  explicit NavigationPanel(Console& console, QWidget* parent = nullptr);

  QString stateText() const;
  QString messageText() const;
  /// The wall target's contact as the navigator's last look measured it ("" when none).
  QString wallContactText() const;
  /// The handle maps' and model's parameters the navigator uses now, identified or configured.
  QString mapsText() const;
  double stopwatchSeconds() const;
  bool stopwatchRunning() const { return stopwatch_running_; }
  int progressPercent() const;

 public slots:
  void onSnapshot(const cathnav::app::AppSnapshot& s);
  void onTargetChanged();
  /// Navigate to the current target (the button and Ctrl+N).
  void navigate();
  void startStopwatch();
  void stopStopwatch();
  void resetStopwatch();

 private:
  void applyTyped();
  /// The OpenIGTLink row: the checkbox follows the server's switch, the label its state.
  void updateNetwork();
  void updateStopwatchLabel();

  Console& console_;
  QButtonGroup* modes_ = nullptr;
  QRadioButton* target_reference_ = nullptr;
  QRadioButton* target_typed_ = nullptr;
  QRadioButton* target_clicked_ = nullptr;
  QDoubleSpinBox* x_ = nullptr;
  QDoubleSpinBox* y_ = nullptr;
  QDoubleSpinBox* z_ = nullptr;
  QComboBox* landmark_ = nullptr;
  QCheckBox* on_tissue_ = nullptr;
  QCheckBox* network_targets_ = nullptr;
  QLabel* network_label_ = nullptr;
  QPushButton* navigate_ = nullptr;
  QLabel* state_ = nullptr;
  QLabel* message_ = nullptr;
  QLabel* distance_ = nullptr;
  QLabel* wall_contact_ = nullptr;
  QLabel* maps_ = nullptr;
  QLabel* target_label_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QLabel* stopwatch_ = nullptr;

  control::NavMode shown_mode_ = control::NavMode::Motorized;
  bool mode_known_ = false;
  QElapsedTimer stopwatch_timer_;
  bool stopwatch_running_ = false;
  double stopwatch_accumulated_s_ = 0.0;
  double start_distance_mm_ = -1.0;
  bool navigation_requested_ = false;
  bool was_active_ = false;  ///< the navigator was initializing or navigating at the last snapshot
  control::NavState last_state_ = control::NavState::Idle;
};

}  // namespace cathnav::ui
