#include "cathnav/ui/navigation_panel.hpp"

#include <QButtonGroup>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QRadioButton>
#include <QShortcut>
#include <QSignalBlocker>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

#include "cathnav/igtl/igtl_server.hpp"
#include "cathnav/ui/console.hpp"
#include "cathnav/ui/ui_style.hpp"

namespace cathnav::ui {

using control::NavMode;
using control::NavState;

NavigationPanel::NavigationPanel(Console& console, QWidget* parent) : QWidget(parent), console_(console) {
  auto* layout = new QVBoxLayout(this);

  // ---- mode
  auto* mode_box = new QGroupBox(tr("Mode"));
  auto* mode_row = new QHBoxLayout(mode_box);
  modes_ = new QButtonGroup(this);
  const std::array<std::pair<NavMode, QString>, 3> modes{{{NavMode::Motorized, tr("&Motorized")},
                                                          {NavMode::Assisted, tr("A&ssisted")},
                                                          {NavMode::Automatic, tr("&Automatic")}}};
  for (const auto& [m, label] : modes) {
    auto* b = new QRadioButton(label);
    b->setObjectName(QStringLiteral("mode%1").arg(QString::fromLatin1(control::navModeName(m))));
    modes_->addButton(b, static_cast<int>(m));
    mode_row->addWidget(b);
  }
  modes_->button(static_cast<int>(NavMode::Motorized))->setChecked(true);
  connect(modes_, &QButtonGroup::idClicked, this, [this](int id) { console_.setMode(static_cast<NavMode>(id)); });
  layout->addWidget(mode_box);

  // ---- target
  auto* target_box = new QGroupBox(tr("Target (automatic mode)"));
  auto* tgrid = new QGridLayout(target_box);
  target_reference_ = new QRadioButton(tr("Reference sensor S3"));
  target_reference_->setObjectName(QStringLiteral("targetReference"));
  target_typed_ = new QRadioButton(tr("T&yped (tracker frame, mm)"));
  target_typed_->setObjectName(QStringLiteral("targetTyped"));
  target_clicked_ = new QRadioButton(tr("Clicked in the 3D view"));
  target_clicked_->setObjectName(QStringLiteral("targetClicked"));
  target_clicked_->setToolTip(tr("Shift+click or double-click in the 3D view to pick a point"));
  target_reference_->setChecked(true);
  auto* tgroup = new QButtonGroup(this);
  tgroup->addButton(target_reference_, static_cast<int>(TargetChoice::ReferenceSensor));
  tgroup->addButton(target_typed_, static_cast<int>(TargetChoice::Typed));
  tgroup->addButton(target_clicked_, static_cast<int>(TargetChoice::Clicked));
  connect(tgroup, &QButtonGroup::idClicked, this, [this](int id) {
    if (id == static_cast<int>(TargetChoice::Typed)) applyTyped();
    else console_.setTargetChoice(static_cast<TargetChoice>(id));
  });
  tgrid->addWidget(target_reference_, 0, 0, 1, 4);
  tgrid->addWidget(target_typed_, 1, 0, 1, 4);
  auto spin = [](const QString& name) {
    auto* s = new QDoubleSpinBox;
    s->setObjectName(name);
    s->setRange(-1000.0, 1000.0);
    s->setDecimals(1);
    s->setSingleStep(1.0);
    s->setSuffix(QStringLiteral(" mm"));
    return s;
  };
  x_ = spin(QStringLiteral("targetX"));
  y_ = spin(QStringLiteral("targetY"));
  z_ = spin(QStringLiteral("targetZ"));
  z_->setValue(-200.0);
  auto* use_typed = new QPushButton(tr("Use"));
  use_typed->setObjectName(QStringLiteral("targetUseTyped"));
  connect(use_typed, &QPushButton::clicked, this, [this] { applyTyped(); });
  tgrid->addWidget(x_, 2, 0);
  tgrid->addWidget(y_, 2, 1);
  tgrid->addWidget(z_, 2, 2);
  tgrid->addWidget(use_typed, 2, 3);
  tgrid->addWidget(target_clicked_, 3, 0, 1, 4);
  int row = 4;
  if (console_.lab().simulated()) {
    landmark_ = new QComboBox;
    landmark_->setObjectName(QStringLiteral("simLandmark"));
    if (const auto ch = console_.lab().chamber())
      for (const auto& lm : ch->landmarks) landmark_->addItem(QString::fromStdString(lm.name));
    const int cur = landmark_->findText(QString::fromStdString(console_.lab().referenceLandmark()));
    if (cur >= 0) landmark_->setCurrentIndex(cur);
    connect(landmark_, &QComboBox::currentTextChanged, this, [this](const QString& name) {
      if (!console_.lab().placeReferenceAt(name.toStdString()))
        emit console_.operatorMessage(tr("unknown landmark %1").arg(name));
    });
    tgrid->addWidget(new QLabel(tr("Simulator: reference coil on")), row, 0, 1, 2);
    tgrid->addWidget(landmark_, row, 2, 1, 2);
    ++row;
  }
  on_tissue_ = new QCheckBox(tr("target on tissue (stop short by the tip radius)"));
  on_tissue_->setChecked(true);
  tgrid->addWidget(on_tissue_, row, 0, 1, 4);
  target_label_ = new QLabel;
  target_label_->setObjectName(QStringLiteral("targetLabel"));
  tgrid->addWidget(target_label_, row + 1, 0, 1, 4);
  // Targets from the network (OpenIGTLink, docs/interop.md): off until the operator ticks it, and
  // only where the lab runs the server. A network target is a goal for automatic navigation,
  // never a motion command; the server also refuses it outside automatic mode and in any halt.
  network_targets_ = new QCheckBox(tr("targets from network (OpenIGTLink)"));
  network_targets_->setObjectName(QStringLiteral("networkTargets"));
  network_label_ = new QLabel;
  network_label_->setObjectName(QStringLiteral("networkLabel"));
  tgrid->addWidget(network_targets_, row + 2, 0, 1, 4);
  tgrid->addWidget(network_label_, row + 3, 0, 1, 4);
  connect(network_targets_, &QCheckBox::toggled, this, [this](bool on) {
    igtl::IgtlServer* server = console_.lab().networkServer();
    if (!server || server->acceptTargets() == on) return;
    server->setAcceptTargets(on);
    // Into the event log, and so into the session: who allowed the network to set targets, when.
    console_.lab().stack().log().append(console_.lab().clock().now_s(), app::EventSeverity::Info, app::EventSource::Operator,
                                        app::EventCode::NetworkConnection,
                                        on ? "operator enabled targets from network" : "operator disabled targets from network");
  });
  layout->addWidget(target_box);
  connect(&console_, &Console::targetChanged, this, &NavigationPanel::onTargetChanged);
  updateNetwork();

  // ---- commands
  auto* cmd = new QGridLayout;
  navigate_ = new QPushButton(tr("&Navigate"));
  navigate_->setObjectName(QStringLiteral("navigate"));
  navigate_->setMinimumHeight(44);
  navigate_->setStyleSheet(QStringLiteral("QPushButton { background-color: #2a7a3a; color: white; font-weight: bold; }"));
  navigate_->setToolTip(tr("Automatic navigation to the target (Ctrl+N)"));
  scaleFont(navigate_, 1.3, true);
  connect(navigate_, &QPushButton::clicked, this, &NavigationPanel::navigate);
  auto* nav_shortcut = new QShortcut(QKeySequence(Qt::CTRL | Qt::Key_N), this);
  nav_shortcut->setContext(Qt::WindowShortcut);
  connect(nav_shortcut, &QShortcut::activated, this, &NavigationPanel::navigate);
  auto* resume = new QPushButton(tr("Res&ume"));
  resume->setObjectName(QStringLiteral("resume"));
  connect(resume, &QPushButton::clicked, &console_, &Console::resume);
  auto* ack = new QPushButton(tr("Ac&knowledge"));
  ack->setObjectName(QStringLiteral("acknowledge"));
  connect(ack, &QPushButton::clicked, &console_, &Console::acknowledge);
  auto* finish = new QPushButton(tr("F&inish task"));
  finish->setObjectName(QStringLiteral("finishTask"));
  connect(finish, &QPushButton::clicked, &console_, &Console::finishTask);
  cmd->addWidget(navigate_, 0, 0, 1, 3);
  cmd->addWidget(resume, 1, 0);
  cmd->addWidget(ack, 1, 1);
  cmd->addWidget(finish, 1, 2);
  layout->addLayout(cmd);

  // ---- readouts
  state_ = new QLabel(tr("Idle"));
  state_->setObjectName(QStringLiteral("navState"));
  state_->setAlignment(Qt::AlignCenter);
  scaleFont(state_, 1.4, true);
  state_->setStyleSheet(badgeStyle(navStateColor(NavState::Idle)));
  message_ = new QLabel;
  message_->setObjectName(QStringLiteral("navMessage"));
  message_->setWordWrap(true);
  distance_ = new QLabel(QStringLiteral("— mm"));
  distance_->setObjectName(QStringLiteral("navDistance"));
  distance_->setAlignment(Qt::AlignCenter);
  scaleFont(distance_, 2.4, true);
  // A wall target's contact, from the beat of the tip against the reference coil: the nearest
  // thing to a contact-force reading a catheter without a force sensor has.
  wall_contact_ = new QLabel;
  wall_contact_->setObjectName(QStringLiteral("navWallContact"));
  wall_contact_->setAlignment(Qt::AlignCenter);
  // What the navigator has learned of this catheter (the knob's dead zone and play, the bending
  // length): an engineer reading a slow approach wants to know which maps it was planned on.
  maps_ = new QLabel;
  maps_->setObjectName(QStringLiteral("navMaps"));
  maps_->setAlignment(Qt::AlignCenter);
  maps_->setWordWrap(true);
  progress_ = new QProgressBar;
  progress_->setObjectName(QStringLiteral("navProgress"));
  progress_->setRange(0, 100);
  progress_->setValue(0);
  progress_->setFormat(tr("progress %p %"));
  layout->addWidget(state_);
  layout->addWidget(distance_);
  layout->addWidget(wall_contact_);
  layout->addWidget(maps_);
  layout->addWidget(progress_);
  layout->addWidget(message_);

  // ---- stopwatch
  auto* sw = new QHBoxLayout;
  stopwatch_ = new QLabel(QStringLiteral("00:00.0"));
  stopwatch_->setObjectName(QStringLiteral("stopwatch"));
  scaleFont(stopwatch_, 1.5, true);
  auto* sw_start = new QPushButton(tr("Start"));
  auto* sw_stop = new QPushButton(tr("Stop"));
  auto* sw_reset = new QPushButton(tr("Reset"));
  connect(sw_start, &QPushButton::clicked, this, &NavigationPanel::startStopwatch);
  connect(sw_stop, &QPushButton::clicked, this, &NavigationPanel::stopStopwatch);
  connect(sw_reset, &QPushButton::clicked, this, &NavigationPanel::resetStopwatch);
  sw->addWidget(new QLabel(tr("Stopwatch")));
  sw->addWidget(stopwatch_, 1);
  sw->addWidget(sw_start);
  sw->addWidget(sw_stop);
  sw->addWidget(sw_reset);
  layout->addLayout(sw);
  layout->addStretch(1);
  onTargetChanged();
}

void NavigationPanel::applyTyped() {
  console_.setManualTarget(Eigen::Vector3d(x_->value(), y_->value(), z_->value()), TargetChoice::Typed);
}

void NavigationPanel::onTargetChanged() {
  switch (console_.targetChoice()) {
    case TargetChoice::ReferenceSensor:
      target_reference_->setChecked(true);
      target_label_->setText(tr("target: the reference coil S3 (low-pass filtered by the navigator)"));
      break;
    case TargetChoice::Typed:
    case TargetChoice::Clicked: {
      (console_.targetChoice() == TargetChoice::Typed ? target_typed_ : target_clicked_)->setChecked(true);
      const Eigen::Vector3d& t = console_.manualTarget_mm();
      target_label_->setText(tr("target: (%1, %2, %3) mm").arg(t.x(), 0, 'f', 1).arg(t.y(), 0, 'f', 1).arg(t.z(), 0, 'f', 1));
      if (console_.targetChoice() == TargetChoice::Clicked) {
        x_->setValue(t.x());
        y_->setValue(t.y());
        z_->setValue(t.z());
      }
      break;
    }
  }
}

void NavigationPanel::navigate() {
  start_distance_mm_ = console_.liveDistance_mm().value_or(-1.0);
  navigation_requested_ = true;
  resetStopwatch();
  startStopwatch();
  const bool on_tissue = on_tissue_->isChecked() && console_.targetChoice() == TargetChoice::ReferenceSensor;
  console_.navigate(on_tissue);
}

void NavigationPanel::startStopwatch() {
  if (stopwatch_running_) return;
  stopwatch_running_ = true;
  stopwatch_timer_.start();
}

void NavigationPanel::stopStopwatch() {
  if (!stopwatch_running_) return;
  stopwatch_accumulated_s_ += static_cast<double>(stopwatch_timer_.nsecsElapsed()) * 1e-9;
  stopwatch_running_ = false;
  updateStopwatchLabel();
}

void NavigationPanel::resetStopwatch() {
  stopwatch_accumulated_s_ = 0.0;
  if (stopwatch_running_) stopwatch_timer_.restart();
  updateStopwatchLabel();
}

double NavigationPanel::stopwatchSeconds() const {
  return stopwatch_accumulated_s_ + (stopwatch_running_ ? static_cast<double>(stopwatch_timer_.nsecsElapsed()) * 1e-9 : 0.0);
}

void NavigationPanel::updateStopwatchLabel() {
  const double s = stopwatchSeconds();
  const int minutes = static_cast<int>(s / 60.0);
  stopwatch_->setText(QStringLiteral("%1:%2").arg(minutes, 2, 10, QLatin1Char('0')).arg(s - 60.0 * minutes, 4, 'f', 1, QLatin1Char('0')));
}

QString NavigationPanel::stateText() const { return state_->text(); }
QString NavigationPanel::messageText() const { return message_->text(); }

QString NavigationPanel::wallContactText() const { return wall_contact_->text(); }
QString NavigationPanel::mapsText() const { return maps_->text(); }
int NavigationPanel::progressPercent() const { return progress_->value(); }

void NavigationPanel::updateNetwork() {
  igtl::IgtlServer* server = console_.lab().networkServer();
  const bool running = server && server->running();
  if (!console_.inPlayback()) network_targets_->setEnabled(running);
  {
    const QSignalBlocker block(network_targets_);
    network_targets_->setChecked(running && server->acceptTargets());
  }
  if (!server) {
    network_label_->setText(tr("OpenIGTLink server off ([igtl] enabled, or start with --igtl)"));
  } else if (!running) {
    const std::string why = console_.lab().networkServerError();
    network_label_->setText(why.empty() ? tr("OpenIGTLink server starts when connected")
                                        : tr("OpenIGTLink server not running: %1").arg(QString::fromStdString(why)));
  } else {
    const igtl::IgtlServerCounters c = server->counters();
    network_label_->setText(tr("OpenIGTLink on port %1: %2 client(s), %3 target(s) taken")
                                .arg(server->port())
                                .arg(static_cast<qulonglong>(c.clients_open))
                                .arg(static_cast<qulonglong>(c.targets_submitted)));
  }
}

void NavigationPanel::onSnapshot(const app::AppSnapshot& s) {
  updateNetwork();
  const auto& nav = s.control.nav;
  if (landmark_ && landmark_->currentText().toStdString() != console_.lab().referenceLandmark()) {
    // Someone else moved the simulated coil (the demo, the tour): show where it is.
    const QSignalBlocker block(landmark_);
    landmark_->setCurrentIndex(landmark_->findText(QString::fromStdString(console_.lab().referenceLandmark())));
  }
  if (!mode_known_ || nav.mode != shown_mode_) {
    mode_known_ = true;
    shown_mode_ = nav.mode;
    if (auto* b = modes_->button(static_cast<int>(nav.mode))) b->setChecked(true);
  }
  QString state = QString::fromStdString(s.control.nav_state);
  if (state.isEmpty()) state = QString::fromLatin1(control::navStateName(nav.state));
  state_->setText(tr("%1 · %2 · %3")
                      .arg(state, QString::fromLatin1(control::navModeName(nav.mode)),
                           QString::fromLatin1(control::navTaskName(nav.task))));
  state_->setStyleSheet(badgeStyle(navStateColor(nav.state)));
  QString msg = QString::fromStdString(nav.message);
  if (s.control.safety != app::SafetyState::Normal && !s.control.safety_reason.empty())
    msg = tr("%1\n[%2] %3").arg(msg, QString::fromLatin1(app::safetyStateName(s.control.safety)),
                                QString::fromStdString(s.control.safety_reason));
  message_->setText(msg);

  const auto d = console_.liveDistance_mm();
  distance_->setText(d ? tr("%1 mm").arg(*d, 0, 'f', 1) : QStringLiteral("— mm"));
  switch (nav.task == control::NavTask::Automatic ? nav.wall_contact : control::WallContact::Unknown) {
    case control::WallContact::Unknown: wall_contact_->clear(); break;
    case control::WallContact::Clear:
      wall_contact_->setText(tr("wall: clear, %1 mm at the top of the beat").arg(nav.wall_clearance_mm, 0, 'f', 1));
      break;
    case control::WallContact::TopOfBeat: wall_contact_->setText(tr("wall: touching at the top of the beat")); break;
    case control::WallContact::AllBeat: wall_contact_->setText(tr("wall: touching all beat")); break;
  }
  if (std::isfinite(nav.knob_dead_zone_deg) && std::isfinite(nav.bending_length_mm)) {
    // Two short lines: one wrapped line came out wider than the dock and was clipped.
    maps_->setText(tr("maps: knob dead zone %1°, k3 %2, play %3° (%5 pairs)\n"
                      "L %4 mm (%6 looks); travel k1 %7, play %8 mm (%9 pairs)")
                       .arg(nav.knob_dead_zone_deg, 0, 'f', 1)
                       .arg(nav.knob_k3, 0, 'f', 3)
                       .arg(nav.knob_gap_deg, 0, 'f', 1)
                       .arg(nav.bending_length_mm, 0, 'f', 1)
                       .arg(nav.knob_look_pairs)
                       .arg(static_cast<qulonglong>(nav.length_looks))
                       .arg(nav.travel_slope, 0, 'f', 3)
                       .arg(nav.travel_backlash_mm, 0, 'f', 2)
                       .arg(nav.travel_look_pairs));
  } else {
    maps_->clear();
  }
  // An automatic navigation started from elsewhere (the demo, the tour, a network target) is
  // timed and tracked like one started from this panel's button.
  const bool active = nav.state == NavState::Initializing || nav.state == NavState::Navigating;
  if (active && !was_active_ && nav.task == control::NavTask::Automatic && !navigation_requested_) {
    start_distance_mm_ = d.value_or(-1.0);
    navigation_requested_ = true;
    resetStopwatch();
    startStopwatch();
  }
  was_active_ = active;
  if (navigation_requested_ && start_distance_mm_ < 0.0 && d) start_distance_mm_ = *d;
  if (navigation_requested_ && d && start_distance_mm_ > 0.0) {
    const double goal_mm = 0.0;
    const double frac = std::clamp((start_distance_mm_ - *d) / std::max(1e-6, start_distance_mm_ - goal_mm), 0.0, 1.0);
    progress_->setValue(nav.state == NavState::Holding && nav.task == control::NavTask::Automatic ? 100
                                                                                                  : static_cast<int>(std::lround(100 * frac)));
  }
  // The stopwatch times a manoeuvre: it stops when the navigator holds, stops or faults.
  if (nav.state != last_state_) {
    if (stopwatch_running_ && navigation_requested_ &&
        (nav.state == NavState::Holding || nav.state == NavState::Stopped || nav.state == NavState::Fault ||
         nav.state == NavState::Stalled)) {
      stopStopwatch();
      navigation_requested_ = false;  // the next navigation, however started, is timed afresh
    }
    last_state_ = nav.state;
  }
  if (stopwatch_running_) updateStopwatchLabel();
}

}  // namespace cathnav::ui
