#include "cathnav/ui/tracking_panel.hpp"

#include <QCheckBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>

#include <cmath>

#include <Eigen/Geometry>

#include "cathnav/model/kinematics.hpp"
#include "cathnav/ui/console.hpp"
#include "cathnav/ui/ui_style.hpp"

namespace cathnav::ui {

namespace {
enum Column { ColSensor, ColPort, ColStatus, ColX, ColY, ColZ, ColAxis, ColRms, kColumns };

QString portName(int handle) {
  return handle == 0 ? QStringLiteral("—") : QStringLiteral("%1").arg(handle, 2, 16, QLatin1Char('0')).toUpper();
}
}  // namespace

TrackingPanel::TrackingPanel(Console& console, QWidget* parent) : QWidget(parent), console_(console) {
  auto* layout = new QVBoxLayout(this);
  auto* buttons = new QHBoxLayout;
  connect_ = new QPushButton(tr("&Connect"));
  connect_->setObjectName(QStringLiteral("trackingConnect"));
  connect_->setToolTip(tr("Start the tracker and the robot: initialise the Aurora, find and enable its ports, start tracking"));
  reset_ = new QPushButton(tr("&Reset tracker"));
  reset_->setObjectName(QStringLiteral("trackingReset"));
  reset_->setToolTip(tr("Re-initialise an Aurora that stayed down after repeated errors"));
  reset_->setEnabled(false);
  tracking_ = new QPushButton(tr("S&top tracking"));
  tracking_->setObjectName(QStringLiteral("trackingStartStop"));
  tracking_->setToolTip(tr("Stop the Aurora's tracking (TSTOP) and start it again (TSTART); nothing moves without tracking"));
  tracking_->setEnabled(false);
  buttons->addWidget(connect_);
  buttons->addWidget(reset_);
  buttons->addWidget(tracking_);
  buttons->addStretch(1);
  layout->addLayout(buttons);
  connect(connect_, &QPushButton::clicked, &console_, &Console::connectLab);
  connect(reset_, &QPushButton::clicked, &console_, &Console::resetTracker);
  connect(tracking_, &QPushButton::clicked, this, [this] { console_.setTracking(!tracking_wanted_); });
  connect(&console_, &Console::labConnected, this, &TrackingPanel::onConnected);

  state_ = new QLabel(tr("not connected"));
  state_->setObjectName(QStringLiteral("trackingState"));
  scaleFont(state_, 1.15, true);
  ports_ = new QLabel(tr("ports: —"));
  ports_->setObjectName(QStringLiteral("trackingPorts"));
  health_ = new QLabel;
  health_->setWordWrap(true);
  layout->addWidget(state_);
  layout->addWidget(ports_);

  table_ = new QTableWidget(app::kSensorRoleCount, kColumns);
  table_->setObjectName(QStringLiteral("trackingTable"));
  table_->setHorizontalHeaderLabels({tr("sensor"), tr("port"), tr("status"), tr("x mm"), tr("y mm"), tr("z mm"),
                                     tr("coil axis (az°, el°)"), tr("RMS")});
  table_->verticalHeader()->setVisible(false);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setSelectionMode(QAbstractItemView::NoSelection);
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  table_->horizontalHeader()->setStretchLastSection(true);
  for (int r = 0; r < app::kSensorRoleCount; ++r) {
    const auto role = static_cast<app::SensorRole>(r);
    for (int c = 0; c < kColumns; ++c) table_->setItem(r, c, new QTableWidgetItem(QStringLiteral("—")));
    table_->item(r, ColSensor)->setText(QStringLiteral("S%1 %2").arg(r + 1).arg(QString::fromLatin1(app::sensorRoleName(role))));
  }
  table_->setFixedHeight(table_->horizontalHeader()->sizeHint().height() +
                         table_->verticalHeader()->defaultSectionSize() * app::kSensorRoleCount + 6);
  layout->addWidget(table_);
  layout->addWidget(health_);

  if (console_.lab().simulated()) {
    line_closed_ = new QCheckBox(tr("Simulator: Aurora serial line closed (fault)"));
    line_closed_->setObjectName(QStringLiteral("simTrackerLineClosed"));
    line_closed_->setToolTip(tr("Hang up the simulated Aurora's line to see the watchdog and the fault banner"));
    connect(line_closed_, &QCheckBox::toggled, this, [this](bool on) {
      console_.lab().setTrackerLineClosed(on);
      // The emulator of the pseudo-terminal lab hangs up for good, like a pulled cable.
      if (on && !console_.lab().trackerLineReconnectable()) {
        line_closed_->setEnabled(false);
        line_closed_->setToolTip(tr("closed until the console restarts (this simulator cannot plug the cable back in)"));
      }
    });
    layout->addWidget(line_closed_);
  }
  layout->addStretch(1);
}

void TrackingPanel::onConnected() {
  connect_->setEnabled(false);
  connect_->setText(tr("Connected"));
  reset_->setEnabled(true);
  tracking_->setEnabled(!console_.inPlayback());
}

QString TrackingPanel::sensorStatusText(app::SensorRole role) const {
  return table_->item(static_cast<int>(role), ColStatus)->text();
}

void TrackingPanel::onSnapshot(const app::AppSnapshot& s) {
  const auto& t = s.tracker;
  const double now = console_.elapsed_s();
  if (rate_t0_s_ < 0.0 || now - rate_t0_s_ >= 1.0) {
    if (rate_t0_s_ >= 0.0) frame_rate_hz_ = static_cast<double>(t.health.frames_published - rate_frames0_) / (now - rate_t0_s_);
    rate_t0_s_ = now;
    rate_frames0_ = t.health.frames_published;
  }
  QString state = QString::fromLatin1(devices::deviceStateName(t.device));
  if (t.down) state = tr("DOWN — press Reset tracker after checking cable and power");
  else if (t.stopped_by_operator) state = tr("tracking stopped (press Start tracking)");
  else if (t.device == devices::DeviceState::Active) state = tr("tracking at %1 Hz").arg(frame_rate_hz_, 0, 'f', 1);
  // The button says what pressing it does: what the tracker thread last reported, not the click.
  tracking_wanted_ = !t.stopped_by_operator;
  tracking_->setText(tracking_wanted_ ? tr("S&top tracking") : tr("S&tart tracking"));
  state_->setText(tr("Aurora (%1): %2").arg(QString::fromStdString(t.name), state));
  state_->setStyleSheet(t.down ? badgeStyle(QColor(190, 30, 30)) : QString());

  QStringList ports;
  for (int r = 0; r < app::kSensorRoleCount; ++r) {
    const auto& sr = s.frame.sensors[r];
    if (s.has_frame && sr.port_handle != 0)
      ports << QStringLiteral("%1 → S%2").arg(portName(sr.port_handle)).arg(r + 1);
  }
  ports_->setText(tr("ports found: %1").arg(ports.isEmpty() ? tr("none yet") : ports.join(QStringLiteral(", "))));

  // A frame older than the stale period is history, not a status: say so rather than "OK".
  const bool fresh = console_.frameFresh();
  for (int r = 0; r < app::kSensorRoleCount; ++r) {
    const auto& sr = s.frame.sensors[r];
    const bool have = s.has_frame;
    auto* st = table_->item(r, ColStatus);
    const app::SensorStatus status = have ? sr.status : app::SensorStatus::NotConnected;
    if (have && !fresh) {
      st->setText(tr("no fresh frame"));
      st->setBackground(QColor(200, 40, 40));
    } else {
      st->setText(QString::fromLatin1(app::sensorStatusName(status)));
      st->setBackground(sensorStatusColor(status));
    }
    st->setForeground(QColor(255, 255, 255));
    table_->item(r, ColPort)->setText(have ? portName(sr.port_handle) : QStringLiteral("—"));
    if (have && sr.hasPose()) {
      const auto& p = sr.pose.position_mm;
      table_->item(r, ColX)->setText(formatMm(p.x(), 1));
      table_->item(r, ColY)->setText(formatMm(p.y(), 1));
      table_->item(r, ColZ)->setText(formatMm(p.z(), 1));
      const Eigen::Vector3d z = sr.pose.orientation * Eigen::Vector3d::UnitZ();
      const double az = std::atan2(z.y(), z.x()) * 180.0 / model::kPi;
      const double el = std::asin(std::clamp(z.z(), -1.0, 1.0)) * 180.0 / model::kPi;
      table_->item(r, ColAxis)->setText(QStringLiteral("%1, %2").arg(az, 0, 'f', 1).arg(el, 0, 'f', 1));
    } else {
      for (int c : {ColX, ColY, ColZ, ColAxis}) table_->item(r, c)->setText(QStringLiteral("—"));
    }
    table_->item(r, ColRms)->setText(have && std::isfinite(sr.rms_error) ? QString::number(sr.rms_error, 'f', 3) : QStringLiteral("—"));
  }
  health_->setText(tr("frame %1 · published %2 · repeated %3 · rejected %4 · timeouts %5 · gaps %6 · re-inits %7%8")
                       .arg(s.frame.frame_number)
                       .arg(t.health.frames_published)
                       .arg(t.health.frames_repeated)
                       .arg(t.health.replies_rejected)
                       .arg(t.health.reply_timeouts)
                       .arg(t.health.frame_number_gaps)
                       .arg(t.health.reinitializations)
                       .arg(t.health.last_error.empty() ? QString()
                                                        : tr("\nlast error: %1").arg(QString::fromStdString(t.health.last_error))));
}

}  // namespace cathnav::ui
