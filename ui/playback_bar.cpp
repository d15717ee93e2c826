#include "cathnav/ui/playback_bar.hpp"

#include <QComboBox>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

#include "cathnav/ui/console.hpp"
#include "cathnav/ui/ui_style.hpp"

namespace cathnav::ui {

const std::vector<double>& PlaybackBar::speeds() {
  // Issue 7's range: 0.1× for a close look at one heartbeat, 100× to skim a long session.
  static const std::vector<double> kSpeeds{0.1, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 100.0};
  return kSpeeds;
}

PlaybackBar::PlaybackBar(Console& console, QWidget* parent) : QWidget(parent), console_(console) {
  setObjectName(QStringLiteral("playbackBar"));
  setAttribute(Qt::WA_StyledBackground, true);
  setStyleSheet(QStringLiteral("#playbackBar { background-color: #23405e; } #playbackBar QLabel { color: white; }"));
  auto* outer = new QVBoxLayout(this);
  outer->setContentsMargins(8, 4, 8, 4);
  info_ = new QLabel;
  info_->setObjectName(QStringLiteral("playbackInfo"));
  info_->setWordWrap(true);
  scaleFont(info_, 1.1, true);
  outer->addWidget(info_);

  auto* row = new QHBoxLayout;
  back_ = new QPushButton(tr("◀|"));
  back_->setObjectName(QStringLiteral("playbackStepBack"));
  back_->setToolTip(tr("one tracker frame back (pauses)"));
  play_ = new QPushButton(tr("▶ Play"));
  play_->setObjectName(QStringLiteral("playbackPlay"));
  play_->setMinimumWidth(96);
  forward_ = new QPushButton(tr("|▶"));
  forward_->setObjectName(QStringLiteral("playbackStepForward"));
  forward_->setToolTip(tr("one tracker frame forward (pauses)"));
  speed_ = new QComboBox;
  speed_->setObjectName(QStringLiteral("playbackSpeed"));
  for (double v : speeds()) speed_->addItem(QStringLiteral("%1×").arg(v), v);
  speed_->setCurrentIndex(3);  // 1×
  speed_->setToolTip(tr("playback speed"));
  slider_ = new QSlider(Qt::Horizontal);
  slider_->setObjectName(QStringLiteral("playbackSlider"));
  slider_->setToolTip(tr("session time: drag to seek"));
  time_ = new QLabel;
  time_->setObjectName(QStringLiteral("playbackTime"));
  time_->setMinimumWidth(230);
  scaleFont(time_, 1.0, true);
  close_ = new QPushButton(tr("Close playback"));
  close_->setObjectName(QStringLiteral("playbackClose"));
  close_->setToolTip(tr("back to the live console"));
  row->addWidget(back_);
  row->addWidget(play_);
  row->addWidget(forward_);
  row->addWidget(speed_);
  row->addStretch(1);
  row->addWidget(close_);
  outer->addLayout(row);
  auto* seek_row = new QHBoxLayout;
  seek_row->addWidget(slider_, 1);
  seek_row->addWidget(time_);
  outer->addLayout(seek_row);

  connect(play_, &QPushButton::clicked, this, [this] {
    const auto* t = console_.transport();
    if (t && t->playing()) console_.playbackPause();
    else console_.playbackPlay();
  });
  connect(back_, &QPushButton::clicked, this, [this] { console_.playbackStepFrame(-1); });
  connect(forward_, &QPushButton::clicked, this, [this] { console_.playbackStepFrame(+1); });
  connect(speed_, qOverload<int>(&QComboBox::currentIndexChanged), this,
          [this](int i) { console_.playbackSetSpeed(speed_->itemData(i).toDouble()); });
  connect(slider_, &QSlider::valueChanged, this, [this](int ms) {
    if (const auto* pb = console_.playback()) console_.playbackSeek(pb->start_s() + ms * 1e-3);
  });
  connect(close_, &QPushButton::clicked, this, &PlaybackBar::closeRequested);
  connect(&console_, &Console::playbackOpened, this, &PlaybackBar::onOpened);
  connect(&console_, &Console::playbackPositionChanged, this, &PlaybackBar::onPosition);
  setVisible(false);
}

QString PlaybackBar::timeText() const { return time_->text(); }

void PlaybackBar::onOpened(const QString& path) {
  const auto* pb = console_.playback();
  if (!pb) return;
  QString what = QString::fromStdString(pb->metaValue("session.kind"));
  const QString started = QString::fromStdString(pb->metaValue("start_time_utc"));
  info_->setText(tr("PLAYBACK of %1%2%3 — live cath lab disconnected: robot controls disabled, nothing is sent "
                    "to the robot%4%5")
                     .arg(QFileInfo(path).fileName(), what.isEmpty() ? QString() : tr(" (%1)").arg(what),
                          started.isEmpty() ? QString() : tr(", recorded %1").arg(started),
                          pb->calibration() ? QString() : tr(" · no recorded calibration: drawn with the console's"),
                          pb->config() ? QString() : tr(" · no usable recorded configuration: the console's is used")));
  info_->setToolTip(pb->config() ? QString() : QString::fromStdString(pb->configError()));
  {
    const QSignalBlocker block(slider_);
    slider_->setRange(0, static_cast<int>(std::lround(pb->duration_s() * 1e3)));
    slider_->setSingleStep(std::max(1, static_cast<int>(std::lround(pb->duration_s() * 1e3 / 200))));
    slider_->setPageStep(std::max(1, static_cast<int>(std::lround(pb->duration_s() * 1e3 / 20))));
    slider_->setValue(0);
  }
  {
    const QSignalBlocker block(speed_);
    speed_->setCurrentIndex(3);  // 1×
  }
}

void PlaybackBar::onPosition(double position_s) {
  const auto* pb = console_.playback();
  const auto* t = console_.transport();
  if (!pb || !t) return;
  {
    const QSignalBlocker block(slider_);
    slider_->setValue(static_cast<int>(std::lround((position_s - pb->start_s()) * 1e3)));
  }
  QString frame;
  if (const auto fi = pb->frameIndexAt(position_s))
    frame = tr(" · frame %1").arg(pb->frame(*fi).frame_number);
  time_->setText(QString::fromStdString(playbackTimeText(position_s, pb->start_s(), pb->end_s())) + frame);
  play_->setText(t->playing() ? tr("❚❚ Pause") : tr("▶ Play"));
}

}  // namespace cathnav::ui
