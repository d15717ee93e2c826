#include "cathnav/ui/main_window.hpp"

#include <QAbstractButton>
#include <QAbstractSlider>
#include <QAbstractSpinBox>
#include <QAction>
#include <QComboBox>
#include <QFileDialog>
#include <QApplication>
#include <QCloseEvent>
#include <QShowEvent>
#include <QTimer>
#include <QDockWidget>
#include <QHBoxLayout>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
#include <QShortcut>
#include <QStatusBar>
#include <QVBoxLayout>

#include <initializer_list>

#include "cathnav/ui/anatomy_panel.hpp"
#include "cathnav/ui/calibration_wizard.hpp"
#include "cathnav/ui/console.hpp"
#include "cathnav/ui/fault_advice.hpp"
#include "cathnav/ui/input_panel.hpp"
#include "cathnav/ui/navigation_panel.hpp"
#include "cathnav/ui/playback_bar.hpp"
#include "cathnav/ui/plots_panel.hpp"
#include "cathnav/ui/robot_panel.hpp"
#include "cathnav/ui/scenario_panel.hpp"
#include "cathnav/ui/tracking_panel.hpp"
#include "cathnav/ui/ui_style.hpp"
#include "cathnav/ui/view3d.hpp"

namespace cathnav::ui {

namespace {
constexpr int kLayoutVersion = 2;  // 2: side columns run the full height, plots under the 3D view
}

QString MainWindow::liveTitle() const {
  const QString lab = QString::fromStdString(console_.lab().description());
  const std::string rec = console_.lab().recordingPath();
  if (rec.empty()) return tr("CathNav — %1 — not recording").arg(lab);
  return tr("CathNav — %1 — recording to %2").arg(lab, QString::fromStdString(rec));
}

MainWindow::MainWindow(Console& console, QWidget* parent) : QMainWindow(parent), console_(console) {
  setObjectName(QStringLiteral("cathnavMainWindow"));
  setWindowTitle(liveTitle());
  setDockOptions(QMainWindow::AnimatedDocks | QMainWindow::AllowNestedDocks | QMainWindow::AllowTabbedDocks);

  // ---- the always-visible bar: STOP, state, distance
  auto* central = new QWidget;
  auto* outer = new QVBoxLayout(central);
  outer->setContentsMargins(4, 4, 4, 4);
  auto* bar = new QHBoxLayout;
  stop_ = new QPushButton(tr("STOP  (Esc)"));
  stop_->setObjectName(QStringLiteral("stopButton"));
  stop_->setMinimumSize(250, 72);
  stop_->setFocusPolicy(Qt::NoFocus);  // it must never be the widget Esc or Space would act on by accident
  stop_->setStyleSheet(QStringLiteral(
      "QPushButton { background-color: #c0151b; color: white; font-size: 22pt; font-weight: bold; border-radius: 8px; }"
      "QPushButton:pressed { background-color: #7a0a0e; }"));
  stop_->setToolTip(tr("Halts the robot at once in every state (Esc, whatever has focus)"));
  connect(stop_, &QPushButton::clicked, this, [this] { console_.stop(QStringLiteral("STOP button")); });
  stop_shortcut_ = new QShortcut(QKeySequence(Qt::Key_Escape), this);
  stop_shortcut_->setContext(Qt::ApplicationShortcut);
  connect(stop_shortcut_, &QShortcut::activated, this, [this] { console_.stop(QStringLiteral("Esc key")); });
  connect(stop_shortcut_, &QShortcut::activatedAmbiguously, this, [this] { console_.stop(QStringLiteral("Esc key")); });
  connect(&console_, &Console::stopIssued, this, [this] { ++stops_issued_; });
  top_state_ = new QLabel(tr("not connected"));
  top_state_->setObjectName(QStringLiteral("topState"));
  top_state_->setAlignment(Qt::AlignCenter);
  top_state_->setMinimumWidth(170);
  scaleFont(top_state_, 1.4, true);
  top_state_->setWordWrap(true);
  top_distance_ = new QLabel(QStringLiteral("— mm"));
  top_distance_->setObjectName(QStringLiteral("topDistance"));
  top_distance_->setAlignment(Qt::AlignCenter);
  top_distance_->setMinimumWidth(190);
  top_distance_->setToolTip(tr("distance from the tip to the target"));
  scaleFont(top_distance_, 2.6, true);
  bar->addWidget(stop_);
  bar->addWidget(top_state_, 1);
  bar->addWidget(top_distance_);
  outer->addLayout(bar);

  playback_bar_ = new PlaybackBar(console_);
  outer->addWidget(playback_bar_);
  connect(playback_bar_, &PlaybackBar::closeRequested, this, &MainWindow::closePlayback);

  banner_ = new QWidget;
  banner_->setObjectName(QStringLiteral("faultBanner"));
  auto* bl = new QHBoxLayout(banner_);
  bl->setContentsMargins(8, 4, 8, 4);
  banner_text_ = new QLabel;
  banner_text_->setObjectName(QStringLiteral("faultBannerText"));
  banner_text_->setWordWrap(true);
  banner_text_->setTextFormat(Qt::RichText);
  scaleFont(banner_text_, 1.2, false);
  bl->addWidget(banner_text_, 1);
  auto* ack = new QPushButton(tr("Acknowledge"));
  connect(ack, &QPushButton::clicked, &console_, &Console::acknowledge);
  auto* resume = new QPushButton(tr("Resume"));
  connect(resume, &QPushButton::clicked, &console_, &Console::resume);
  bl->addWidget(resume);
  bl->addWidget(ack);
  banner_->setVisible(false);
  outer->addWidget(banner_);

  view_ = new View3D(console_);
  view_->setObjectName(QStringLiteral("view3d"));
  outer->addWidget(view_, 1);
  setCentralWidget(central);

  // ---- panels
  tracking_ = new TrackingPanel(console_);
  navigation_ = new NavigationPanel(console_);
  input_ = new InputPanel(console_);
  robot_ = new RobotPanel(console_);
  scenarios_ = new ScenarioPanel(console_);
  plots_ = new PlotsPanel(console_);
  anatomy_ = new AnatomyPanel(console_);
  addPanel(tracking_, tr("Tracking"), QStringLiteral("dockTracking"), Qt::LeftDockWidgetArea);
  addPanel(navigation_, tr("Navigation"), QStringLiteral("dockNavigation"), Qt::RightDockWidgetArea);
  addPanel(input_, tr("3D input"), QStringLiteral("dock3dInput"), Qt::RightDockWidgetArea);
  addPanel(robot_, tr("Robot"), QStringLiteral("dockRobot"), Qt::LeftDockWidgetArea);
  addPanel(scenarios_, tr("Scenarios"), QStringLiteral("dockScenarios"), Qt::LeftDockWidgetArea);
  addPanel(plots_, tr("Plots"), QStringLiteral("dockPlots"), Qt::BottomDockWidgetArea);
  addPanel(anatomy_, tr("Anatomy"), QStringLiteral("dockAnatomy"), Qt::RightDockWidgetArea);
  // The side columns take the full height (their tables and forms need it); the plots sit under
  // the 3D view instead of across the whole window.
  setCorner(Qt::BottomLeftCorner, Qt::LeftDockWidgetArea);
  setCorner(Qt::BottomRightCorner, Qt::RightDockWidgetArea);
  tabifyDockWidget(docks_[3], docks_[4]);  // robot | scenarios
  tabifyDockWidget(docks_[1], docks_[2]);  // navigation | 3D input
  tabifyDockWidget(docks_[2], docks_[6]);  // navigation | 3D input | anatomy
  docks_[3]->raise();
  docks_[1]->raise();

  connect(&console_, &Console::snapshotUpdated, tracking_, &TrackingPanel::onSnapshot);
  connect(&console_, &Console::snapshotUpdated, navigation_, &NavigationPanel::onSnapshot);
  connect(&console_, &Console::snapshotUpdated, input_, &InputPanel::onSnapshot);
  connect(&console_, &Console::snapshotUpdated, robot_, &RobotPanel::onSnapshot);
  connect(&console_, &Console::snapshotUpdated, scenarios_, &ScenarioPanel::onSnapshot);
  connect(&console_, &Console::snapshotUpdated, plots_, &PlotsPanel::onSnapshot);
  connect(&console_, &Console::snapshotUpdated, view_, &View3D::onSnapshot);
  connect(&console_, &Console::snapshotUpdated, this, &MainWindow::onSnapshot);
  connect(&console_, &Console::perfUpdated, this, &MainWindow::onPerf);
  connect(&console_, &Console::targetChanged, view_, qOverload<>(&QWidget::update));
  connect(view_, &View3D::anatomyPicked, anatomy_, &AnatomyPanel::onAnatomyPicked);
  connect(view_, &View3D::targetPicked, this,
          [this](const Eigen::Vector3d& p) { console_.setManualTarget(p, TargetChoice::Clicked); });

  // ---- status bar
  status_tracker_ = new QLabel(tr("tracker: —"));
  status_tracker_->setObjectName(QStringLiteral("statusTracker"));
  status_robot_ = new QLabel(tr("robot: —"));
  status_robot_->setObjectName(QStringLiteral("statusRobot"));
  status_safety_ = new QLabel(tr("safety: —"));
  status_safety_->setObjectName(QStringLiteral("statusSafety"));
  status_perf_ = new QLabel;
  status_perf_->setObjectName(QStringLiteral("statusPerf"));
  status_message_ = new QLabel;
  status_message_->setObjectName(QStringLiteral("statusMessage"));
  statusBar()->addWidget(status_tracker_);
  statusBar()->addWidget(status_robot_);
  statusBar()->addWidget(status_safety_);
  statusBar()->addWidget(status_message_, 1);
  statusBar()->addPermanentWidget(status_perf_);
  connect(&console_, &Console::operatorMessage, this, [this](const QString& m) { status_message_->setText(m); });
  connect(plots_, &PlotsPanel::exported, this, [this](const QString& m) { status_message_->setText(m); });

  // Playback: the plots start again whenever time jumps back; the controls follow the console.
  connect(&console_, &Console::playbackRewound, plots_, &PlotsPanel::clear);
  connect(&console_, &Console::playbackOpened, this, [this](const QString& path) {
    plots_->clear();
    setRobotControlsDisabledForPlayback(true);
    playback_bar_->setVisible(true);
    banner_->setVisible(false);
    setWindowTitle(tr("CathNav — playback of %1").arg(path));
    status_message_->setText(tr("playing back %1: the robot is not commanded").arg(path));
  });
  connect(&console_, &Console::playbackClosed, this, [this] {
    plots_->clear();
    setRobotControlsDisabledForPlayback(false);
    playback_bar_->setVisible(false);
    setWindowTitle(liveTitle());
    top_state_->setToolTip(QString());
    status_message_->setText(tr("playback closed: live console"));
  });

  buildMenus();
  resize(1500, 980);
  applyDefaultSizes();
  restoreLayout();
}

MainWindow::~MainWindow() = default;

QDockWidget* MainWindow::addPanel(QWidget* panel, const QString& title, const QString& object_name, Qt::DockWidgetArea area) {
  auto* dock = new QDockWidget(title, this);
  dock->setObjectName(object_name);
  auto* scroll = new QScrollArea;
  scroll->setWidget(panel);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  dock->setWidget(scroll);
  addDockWidget(area, dock);
  docks_.push_back(dock);
  return dock;
}

void MainWindow::buildMenus() {
  auto* file = menuBar()->addMenu(tr("&File"));
  auto* connect_action = file->addAction(tr("&Connect"), &console_, &Console::connectLab);
  connect_action->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_K));
  robot_actions_.push_back(connect_action);
  file->addSeparator();
  auto* open_pb = file->addAction(tr("&Open session for playback…"), this, &MainWindow::choosePlaybackFile);
  open_pb->setShortcut(QKeySequence::Open);
  open_pb->setObjectName(QStringLiteral("actionOpenPlayback"));
  auto* close_pb = file->addAction(tr("C&lose playback"), this, &MainWindow::closePlayback);
  close_pb->setObjectName(QStringLiteral("actionClosePlayback"));
  close_pb->setEnabled(false);
  connect(&console_, &Console::playbackOpened, close_pb, [close_pb] { close_pb->setEnabled(true); });
  connect(&console_, &Console::playbackClosed, close_pb, [close_pb] { close_pb->setEnabled(false); });
  file->addSeparator();
  file->addAction(tr("Export plots as PNG…"), plots_, [this] { plots_->exportPng(QStringLiteral("cathnav-plots.png")); });
  file->addSeparator();
  file->addAction(tr("&Quit"), this, &QWidget::close, QKeySequence::Quit);

  auto* view = menuBar()->addMenu(tr("&View"));
  for (auto* d : docks_) view->addAction(d->toggleViewAction());
  view->addSeparator();
  view->addAction(tr("Show all panels"), this, &MainWindow::showAllPanels);
  view->addSeparator();
  view->addAction(tr("Anterior view"), view_, [this] { view_->setNamedView(NamedView::Anterior); });
  view->addAction(tr("Lateral view"), view_, [this] { view_->setNamedView(NamedView::Lateral); });
  view->addAction(tr("Superior view"), view_, [this] { view_->setNamedView(NamedView::Superior); });
  view->addAction(tr("Re-centre"), view_, &View3D::recenter);
  auto* env = view->addAction(tr("Workspace envelope"));
  env->setCheckable(true);
  env->setChecked(view_->showEnvelope());
  connect(env, &QAction::toggled, view_, &View3D::setShowEnvelope);
  auto* chamber = view->addAction(tr("Chamber surface"));
  chamber->setCheckable(true);
  chamber->setChecked(view_->showChamber());
  connect(chamber, &QAction::toggled, view_, &View3D::setShowChamber);

  auto* tools = menuBar()->addMenu(tr("&Tools"));
  auto* calib = tools->addAction(tr("&Calibration wizard…"), this, &MainWindow::openCalibrationWizard);
  calib->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_C));
  robot_actions_.push_back(calib);
  robot_actions_.push_back(tools->addAction(tr("&Home robot"), &console_, &Console::home));
  robot_actions_.push_back(tools->addAction(tr("Reset &tracker"), &console_, &Console::resetTracker));
  robot_actions_.push_back(tools->addAction(tr("Reset &robot"), &console_, &Console::resetRobot));
  tools->addSeparator();
  engineer_ = tools->addAction(tr("&Engineer mode (VXM console)"));
  engineer_->setCheckable(true);
  connect(engineer_, &QAction::toggled, this, &MainWindow::setEngineerMode);

  auto* help = menuBar()->addMenu(tr("&Help"));
  help->addAction(tr("&About CathNav"), this, [this] {
    QMessageBox::about(this, tr("About CathNav"),
                       tr("CathNav — robot-assisted intracardiac catheter navigation.\nRunning on: %1")
                           .arg(QString::fromStdString(console_.lab().description())));
  });
}

bool MainWindow::openPlaybackFile(const QString& path) {
  if (scenarios_->running()) {
    status_message_->setText(tr("cannot open a playback while a scenario runs: cancel it first"));
    return false;
  }
  if (console_.inPlayback()) console_.closePlayback();
  QString error;
  if (!console_.openPlayback(path, &error)) {
    status_message_->setText(error);
    return false;
  }
  return true;
}

void MainWindow::choosePlaybackFile() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Open session for playback"), QString(),
                                                    tr("CathNav sessions (*.cathnav *.sqlite *.db);;All files (*)"));
  if (path.isEmpty()) return;
  if (!openPlaybackFile(path)) QMessageBox::warning(this, tr("Playback"), statusMessageText());
}

void MainWindow::closePlayback() { console_.closePlayback(); }

void MainWindow::setRobotControlsDisabledForPlayback(bool disabled) {
  if (disabled) {
    if (!disabled_for_playback_.empty()) return;
    input_->setEnabledInput(false);  // the dead-man is released before its checkbox is disabled
    const QString why = tr("disabled during playback: the console does not command the robot (File → Close playback)");
    for (QWidget* panel : std::initializer_list<QWidget*>{tracking_, navigation_, input_, robot_, scenarios_}) {
      QList<QWidget*> controls;
      for (auto* w : panel->findChildren<QAbstractButton*>()) controls << w;
      for (auto* w : panel->findChildren<QAbstractSpinBox*>()) controls << w;
      for (auto* w : panel->findChildren<QComboBox*>()) controls << w;
      for (auto* w : panel->findChildren<QAbstractSlider*>()) controls << w;
      for (QWidget* w : controls) {
        if (!w->isEnabled()) continue;
        disabled_for_playback_.push_back({w, w->toolTip(), w->styleSheet()});
        w->setEnabled(false);
        // A styled button (Navigate) would still look live when disabled.
        if (!w->styleSheet().isEmpty()) w->setStyleSheet(QStringLiteral("background-color: #8c8c8c; color: #dcdcdc;"));
        w->setToolTip(w->toolTip().isEmpty() ? why : w->toolTip() + QStringLiteral("\n") + why);
      }
    }
    for (QAction* a : robot_actions_) a->setEnabled(false);
    dock_titles_.clear();
    for (int i : {0, 1, 2, 3, 4}) {
      dock_titles_.push_back(docks_[i]->windowTitle());
      docks_[i]->setWindowTitle(tr("%1 (playback: controls disabled)").arg(docks_[i]->windowTitle()));
    }
    if (wizard_) wizard_->hide();
  } else {
    for (auto& c : disabled_for_playback_) {
      if (!c.widget) continue;
      c.widget->setEnabled(true);
      c.widget->setToolTip(c.tooltip);
      c.widget->setStyleSheet(c.style_sheet);
    }
    disabled_for_playback_.clear();
    for (QAction* a : robot_actions_) a->setEnabled(true);
    for (std::size_t i = 0; i < dock_titles_.size(); ++i) docks_[i]->setWindowTitle(dock_titles_[i]);
    dock_titles_.clear();
  }
}

void MainWindow::setEngineerMode(bool on) {
  if (engineer_ && engineer_->isChecked() != on) engineer_->setChecked(on);
  robot_->setEngineerMode(on);
  QSettings().setValue(QStringLiteral("engineer_mode"), on);
}

CalibrationWizard* MainWindow::openCalibrationWizard() {
  if (console_.inPlayback()) {
    status_message_->setText(tr("the calibration wizard is not available during playback"));
    return nullptr;
  }
  if (!wizard_) wizard_ = new CalibrationWizard(console_, this);
  wizard_->show();
  wizard_->raise();
  return wizard_;
}

void MainWindow::showAllPanels() {
  for (auto* d : docks_) {
    d->setFloating(false);
    d->show();
  }
  // Untabify so that every panel is on screen at once: tracking, robot and scenarios on the
  // left, navigation and the 3D input on the right, the plots across the bottom.
  addDockWidget(Qt::LeftDockWidgetArea, docks_[0]);
  splitDockWidget(docks_[0], docks_[3], Qt::Vertical);
  splitDockWidget(docks_[3], docks_[4], Qt::Vertical);
  addDockWidget(Qt::RightDockWidgetArea, docks_[1]);
  splitDockWidget(docks_[1], docks_[2], Qt::Vertical);
  tabifyDockWidget(docks_[2], docks_[6]);  // the anatomy panel shares the 3D input's place
  docks_[2]->raise();
  addDockWidget(Qt::BottomDockWidgetArea, docks_[5]);
  applyDefaultSizes();
  if (isVisible()) QTimer::singleShot(0, this, [this] { applyDefaultSizes(); });
}

void MainWindow::applyDefaultSizes() {
  // Widths that show every column of the tracking table and the robot panel, and the navigation
  // form without a scroll bar, on a 1600-pixel-wide screen; the 3D view takes what is left.
  const int w = std::max(width(), 1200);
  const int left = std::clamp(w * 34 / 100, 480, 640);
  const int right = std::clamp(w * 31 / 100, 420, 560);
  resizeDocks({docks_[0], docks_[1]}, {left, right}, Qt::Horizontal);
  const int h = std::max(height(), 700);
  resizeDocks({docks_[0], docks_[3]}, {h * 40 / 100, h * 60 / 100}, Qt::Vertical);
  if (!docks_[4]->isHidden() && !tabifiedDockWidgets(docks_[4]).contains(docks_[3])) {
    resizeDocks({docks_[0], docks_[3], docks_[4]}, {h * 34 / 100, h * 34 / 100, h * 32 / 100}, Qt::Vertical);
  }
  if (!tabifiedDockWidgets(docks_[2]).contains(docks_[1])) {
    resizeDocks({docks_[1], docks_[2]}, {h * 68 / 100, h * 32 / 100}, Qt::Vertical);
  }
  resizeDocks({docks_[5]}, {h * 40 / 100}, Qt::Vertical);
}

void MainWindow::restoreLayout() {
  QSettings s;
  if (s.value(QStringLiteral("layout_version")).toInt() == kLayoutVersion) {
    restoreGeometry(s.value(QStringLiteral("geometry")).toByteArray());
    layout_restored_ = restoreState(s.value(QStringLiteral("window_state")).toByteArray(), kLayoutVersion);
  }
  setEngineerMode(s.value(QStringLiteral("engineer_mode"), false).toBool());
}

void MainWindow::saveLayout() const {
  QSettings s;
  s.setValue(QStringLiteral("layout_version"), kLayoutVersion);
  s.setValue(QStringLiteral("geometry"), saveGeometry());
  s.setValue(QStringLiteral("window_state"), saveState(kLayoutVersion));
}

void MainWindow::showEvent(QShowEvent* e) {
  QMainWindow::showEvent(e);
  // Dock sizes set before the first show are overridden by the panels' size hints once the
  // window is laid out; the default layout is therefore sized again right after it appears.
  if (!layout_restored_ && !default_sizes_applied_) {
    default_sizes_applied_ = true;
    QTimer::singleShot(0, this, [this] { applyDefaultSizes(); });
  }
}

void MainWindow::closeEvent(QCloseEvent* e) {
  saveLayout();
  // Leaving the console halts the robot first; the caller of exec() then shuts the lab down.
  console_.stop(QStringLiteral("window closed"));
  QMainWindow::closeEvent(e);
}

QString MainWindow::faultBannerText() const { return banner_->isVisible() || !banner_->isHidden() ? banner_text_->text() : QString(); }

QString MainWindow::statusMessageText() const { return status_message_->text(); }

QString MainWindow::statusBarText() const {
  return QStringLiteral("%1 | %2 | %3 | %4")
      .arg(status_tracker_->text(), status_robot_->text(), status_safety_->text(), status_perf_->text());
}

void MainWindow::onSnapshot(const app::AppSnapshot& s) {
  const auto& nav = s.control.nav;
  top_state_->setText(QStringLiteral("%1 · %2").arg(QString::fromLatin1(control::navStateName(nav.state)),
                                                     QString::fromLatin1(app::safetyStateName(s.control.safety))));
  top_state_->setStyleSheet(badgeStyle(s.control.safety == app::SafetyState::Normal ? navStateColor(nav.state)
                                                                                     : safetyStateColor(s.control.safety)));
  const auto d = console_.liveDistance_mm();
  top_distance_->setText(d ? tr("%1 mm").arg(*d, 0, 'f', 1) : QStringLiteral("— mm"));

  if (console_.inPlayback()) {
    // The recording's state, not the lab's: no advice to act on, no device states to show.
    // In the playback bar's colour: the state is the recording's, not the robot's.
    top_state_->setText(s.control.nav_state.empty() ? tr("recorded") : QString::fromStdString(s.control.nav_state));
    top_state_->setToolTip(tr("the recorded navigator state (playback)"));
    top_state_->setStyleSheet(badgeStyle(QColor(35, 64, 94)));
    banner_->setVisible(false);
    status_tracker_->setText(tr("tracker: recorded frame %1").arg(s.has_frame ? QString::number(s.frame.frame_number) : tr("—")));
    status_robot_->setText(tr("robot: not commanded (playback)"));
    status_safety_->setText(tr("safety: —"));
    status_safety_->setStyleSheet(QString());
    return;
  }

  const auto advice = adviseOperator(s, console_.lab().started());
  QStringList lines;
  AdviceLevel worst = AdviceLevel::Info;
  for (const auto& a : advice) {
    if (a.level == AdviceLevel::Info && advice.size() > 1) continue;
    worst = std::max(worst, a.level);
    lines << QStringLiteral("<b>%1</b> — %2").arg(QString::fromStdString(a.what).toHtmlEscaped(),
                                                  QString::fromStdString(a.action).toHtmlEscaped());
  }
  const bool show = !lines.isEmpty() && worst != AdviceLevel::Info;
  if (show) {
    banner_text_->setText(lines.join(QStringLiteral("<br>")));
    banner_->setStyleSheet(QStringLiteral("#faultBanner { %1 }").arg(badgeStyle(adviceColor(worst))));
    banner_text_->setStyleSheet(QStringLiteral("color: white;"));
  }
  banner_->setVisible(show);

  status_tracker_->setText(tr("tracker: %1").arg(QString::fromStdString(trackerStateText(s))));
  status_robot_->setText(tr("robot: %1").arg(QString::fromStdString(robotStateText(s))));
  status_safety_->setText(tr("safety: %1").arg(QString::fromLatin1(app::safetyStateName(s.control.safety))));
  status_safety_->setStyleSheet(badgeStyle(safetyStateColor(s.control.safety)));
}

void MainWindow::onPerf(const ConsolePerf& p) {
  status_perf_->setText(tr("render %1 Hz · plots %2 Hz · missed frames %3 · latency p99 %4 ms")
                            .arg(p.render_rate_hz, 0, 'f', 0)
                            .arg(p.plot_rate_hz, 0, 'f', 0)
                            .arg(p.control_frames_missed)
                            .arg(p.latency_p99_ms, 0, 'f', 2));
}

}  // namespace cathnav::ui
