#pragma once
// The console's main window (fig 3.9 rearranged around the 3D view that §6.3.1 asked for):
// an always-visible bar with the large STOP (Esc from anywhere in the application), the
// navigator's state and the distance in large type; the fault banner under it; the 3D view in
// the middle; the panels as dock widgets the operator can arrange (the layout is remembered in
// QSettings); the device states and the console's counters in the status bar.
#include <QMainWindow>
#include <QPointer>
#include <QString>

#include <vector>

#include "cathnav/app/control_status.hpp"
#include "cathnav/ui/console_perf.hpp"

class QAction;
class QDockWidget;
class QLabel;
class QPushButton;
class QShortcut;

namespace cathnav::ui {

class AnatomyPanel;
class CalibrationWizard;
class Console;
class InputPanel;
class NavigationPanel;
class PlaybackBar;
class PlotsPanel;
class RobotPanel;
class ScenarioPanel;
class TrackingPanel;
class View3D;

class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  explicit MainWindow(Console& console, QWidget* parent = nullptr);
  ~MainWindow() override;

  Console& console() { return console_; }
  TrackingPanel* trackingPanel() const { return tracking_; }
  NavigationPanel* navigationPanel() const { return navigation_; }
  InputPanel* inputPanel() const { return input_; }
  RobotPanel* robotPanel() const { return robot_; }
  ScenarioPanel* scenarioPanel() const { return scenarios_; }
  PlotsPanel* plotsPanel() const { return plots_; }
  AnatomyPanel* anatomyPanel() const { return anatomy_; }
  View3D* view3d() const { return view_; }
  PlaybackBar* playbackBar() const { return playback_bar_; }
  QPushButton* stopButton() const { return stop_; }
  /// The fault banner (hidden when everything is normal) and its text.
  QWidget* faultBanner() const { return banner_; }
  QString faultBannerText() const;
  QString statusBarText() const;
  /// The message part of the status bar (refusals, errors, what the console is doing).
  QString statusMessageText() const;
  std::uint64_t stopsIssued() const { return stops_issued_; }

  /// Shows every dock (the "all panels open" layout of the performance run).
  void showAllPanels();
  void restoreLayout();
  void saveLayout() const;

 public slots:
  /// Opens a recorded session for playback (File → Open session for playback…, --playback).
  /// Refused while a scenario runs. On failure returns false and shows why in the status bar;
  /// the console stays live.
  bool openPlaybackFile(const QString& path);
  /// Asks for a file, then openPlaybackFile; a failure is also shown in a message box.
  void choosePlaybackFile();
  void closePlayback();
  CalibrationWizard* openCalibrationWizard();
  void setEngineerMode(bool on);

 protected:
  void closeEvent(QCloseEvent* e) override;
  void showEvent(QShowEvent* e) override;

 private:
  /// The title of the live console: the lab and where this session is being recorded.
  QString liveTitle() const;
  QDockWidget* addPanel(QWidget* panel, const QString& title, const QString& object_name, Qt::DockWidgetArea area);
  void onSnapshot(const app::AppSnapshot& s);
  void onPerf(const ConsolePerf& p);
  void buildMenus();
  /// Disables (true) every control that would command the robot, saying why in its tooltip and
  /// in the dock titles; false restores them as they were.
  void setRobotControlsDisabledForPlayback(bool disabled);
  /// Dock sizes of the default layout, scaled to the window.
  void applyDefaultSizes();
  bool layout_restored_ = false;
  bool default_sizes_applied_ = false;

  Console& console_;
  TrackingPanel* tracking_ = nullptr;
  NavigationPanel* navigation_ = nullptr;
  InputPanel* input_ = nullptr;
  RobotPanel* robot_ = nullptr;
  ScenarioPanel* scenarios_ = nullptr;
  PlotsPanel* plots_ = nullptr;
  AnatomyPanel* anatomy_ = nullptr;
  View3D* view_ = nullptr;
  QPushButton* stop_ = nullptr;
  QShortcut* stop_shortcut_ = nullptr;
  QLabel* top_state_ = nullptr;
  QLabel* top_distance_ = nullptr;
  QWidget* banner_ = nullptr;
  QLabel* banner_text_ = nullptr;
  QLabel* status_tracker_ = nullptr;
  QLabel* status_robot_ = nullptr;
  QLabel* status_safety_ = nullptr;
  QLabel* status_perf_ = nullptr;
  QLabel* status_message_ = nullptr;
  QAction* engineer_ = nullptr;
  PlaybackBar* playback_bar_ = nullptr;
  std::vector<QAction*> robot_actions_;  ///< menu actions that command the lab
  struct DisabledControl {
    QPointer<QWidget> widget;
    QString tooltip;
    QString style_sheet;
  };
  std::vector<DisabledControl> disabled_for_playback_;
  std::vector<QString> dock_titles_;
  CalibrationWizard* wizard_ = nullptr;
  std::vector<QDockWidget*> docks_;
  std::uint64_t stops_issued_ = 0;
};

}  // namespace cathnav::ui
