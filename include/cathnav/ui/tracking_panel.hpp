#pragma once
// Tracking panel (§3.5.5 area 1, "Aurora"): connect, reset/re-initialise the tracker, the ports
// found, and per sensor its position, orientation, RMS error and status, each status with a
// colour AND a word (colour alone is not enough at a distance or for colour-blind operators).
#include <QWidget>

#include <cstdint>

#include "cathnav/app/control_status.hpp"

class QLabel;
class QPushButton;
class QTableWidget;
class QCheckBox;

namespace cathnav::ui {

class Console;

class TrackingPanel : public QWidget {
  Q_OBJECT
 public:
  explicit TrackingPanel(Console& console, QWidget* parent = nullptr);

  /// The status text shown for a sensor (tests read it).
  QString sensorStatusText(app::SensorRole role) const;
  /// Frames per second measured from the tracker's frame counter.
  double measuredFrameRate_hz() const { return frame_rate_hz_; }

 public slots:
  void onSnapshot(const cathnav::app::AppSnapshot& s);
  void onConnected();

 private:
  Console& console_;
  QPushButton* connect_ = nullptr;
  QPushButton* reset_ = nullptr;
  QPushButton* tracking_ = nullptr;  ///< Stop tracking / Start tracking
  bool tracking_wanted_ = true;
  QCheckBox* line_closed_ = nullptr;
  QLabel* state_ = nullptr;
  QLabel* ports_ = nullptr;
  QLabel* health_ = nullptr;
  QTableWidget* table_ = nullptr;

  double rate_t0_s_ = -1.0;
  std::uint64_t rate_frames0_ = 0;
  double frame_rate_hz_ = 0.0;
};

}  // namespace cathnav::ui
