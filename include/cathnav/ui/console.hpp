#pragma once
// The console's one link to the cath lab: a QTimer in the GUI thread reads the stack's snapshot
// without ever waiting (trySnapshot; a busy buffer means "next tick"), hands the copy to every
// panel, keeps the console's counters and forwards the operator's commands. No panel talks to
// the stack directly, so no widget can block on a device or a lock the control thread holds.
//
// The timer polls faster than the tracker (every 10 ms) but the panels are handed a snapshot
// only when it carries a new tracker frame (or, without frames, every display period): the plots
// see the frames at the tracker's rate instead of beating against it, and the views repaint no
// more often than there is something new to show.
#include <QElapsedTimer>
#include <QFile>
#include <QObject>
#include <QString>
#include <QTimer>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cathnav/anatomy/registration.hpp"
#include "cathnav/anatomy/triangle_mesh.hpp"

#include "cathnav/app/control_status.hpp"
#include "cathnav/app/navigation_core.hpp"
#include "cathnav/common/clock.hpp"
#include "cathnav/ui/cath_lab.hpp"
#include "cathnav/ui/console_perf.hpp"
#include "cathnav/ui/session_playback.hpp"

namespace cathnav::ui {

/// Where the automatic-mode target comes from (navigation panel, 3D view).
enum class TargetChoice { ReferenceSensor, Typed, Clicked };

/// One landmark of the anatomy registration: a point on the mesh in its own (image) frame and
/// the same anatomical point touched with the tracked tip, in the tracker frame (mm).
struct RegistrationPair {
  Eigen::Vector3d mesh_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d tracker_mm = Eigen::Vector3d::Zero();
};

class Console : public QObject {
  Q_OBJECT
 public:
  explicit Console(CathLab& lab, QObject* parent = nullptr);
  ~Console() override;

  CathLab& lab() { return lab_; }
  /// The lab's configuration; during playback the session's own when it recorded a valid one.
  const config::AppConfig& config() const;

  /// Starts the GUI timer: polls every `poll_ms`; without new frames the panels still get a
  /// snapshot every `display_ms` (device states, counters).
  void startTimer(int poll_ms = 10, int display_ms = 25);
  void stopTimer();
  /// Writes the counters to `path` as CSV every `interval_s` (and to the log as one line).
  bool setPerfLog(const QString& path, double interval_s = 1.0);
  void setPerfLogInterval(double interval_s) { perf_log_interval_s_ = interval_s; }

  bool hasSnapshot() const { return has_snapshot_; }
  const app::AppSnapshot& latest() const { return latest_; }
  ConsolePerf perf() const;
  /// Seconds since the console was made (the time axis of the plots); during playback the
  /// session time since the recording's start.
  double elapsed_s() const;
  /// The calibration the tip and the catheter are drawn with: the recorded one during playback
  /// (when the session has one), else the lab's.
  model::CalibrationVectors calibration() const;

  // ---- playback of a recorded session ----------------------------------------------------
  // While a session is open for playback the console reads no snapshot from the lab and sends
  // it no command except STOP: the panels get snapshots rebuilt from the recording
  // (SessionPlayback::snapshotAt) and every operator command is refused with a message.
  /// Opens `path` paused at its start; halts a connected robot first (nothing would show its
  /// motion any more). On failure returns false, says why in `error` and operatorMessage, and
  /// leaves the console as it was.
  bool openPlayback(const QString& path, QString* error = nullptr);
  void closePlayback();
  bool inPlayback() const { return playback_ != nullptr; }
  const SessionPlayback* playback() const { return playback_.get(); }
  const PlaybackTransport* transport() const { return transport_.get(); }
  /// Session time shown now (absolute t_s of the recording); 0 when not in playback.
  double playbackPosition_s() const;
  /// The time source of play (a SteadyClock unless a test injects one; it must outlive the console).
  void setPlaybackClock(const Clock& clock) { playback_clock_ = &clock; }

  // ---- target --------------------------------------------------------------------------
  TargetChoice targetChoice() const { return target_choice_; }
  /// The typed or clicked target (tracker frame, mm).
  const Eigen::Vector3d& manualTarget_mm() const { return manual_target_mm_; }
  /// The point automatic navigation heads for now: the reference coil when that is the source
  /// (nullopt while it is not tracked), else the typed/clicked point.
  std::optional<Eigen::Vector3d> currentTarget_mm() const;

  /// The newest frame is fresh: received within the configuration's stale period
  /// (tracker.stale_after_s) on the lab's clock. A stale frame is shown greyed and never as a
  /// position: the tip, the reference coil and the distance are then unknown.
  bool frameFresh() const;
  /// The tip O6 of the newest fresh frame by Alg 3.3 (nullopt while a shaft coil is not tracked).
  std::optional<Eigen::Vector3d> tip_mm() const;
  /// |target − tip| of the newest frame (fig 5.5's distance), nullopt when either is unknown.
  std::optional<double> liveDistance_mm() const;

  // ---- anatomy mesh and its registration to the tracker (issue 8) -------------------------
  // The mesh stays in its own frame (the segmentation's image frame, as 3D Slicer exported it);
  // a paired-point registration maps it into the tracker frame, and the 3D view draws and picks
  // on that transformed copy. Every failure is returned as text and leaves the state as it was.
  /// Reads an STL, OBJ or PLY file (anatomy::loadMesh) and indexes it. A new mesh drops the
  /// pairs and the registration of the previous one (their mesh points were in its frame).
  /// Records "anatomy.mesh_file" into the live session (and empties the registration keys
  /// when a previous registration is dropped).
  bool loadAnatomyMesh(const QString& path, QString* error = nullptr);
  bool hasAnatomyMesh() const { return mesh_index_ != nullptr; }
  /// The loaded mesh in its own frame (as indexed: degenerate faces removed); nullptr without one.
  const anatomy::TriangleMesh* anatomyMesh() const { return mesh_index_ ? &mesh_index_->mesh() : nullptr; }
  const anatomy::MeshIndex* anatomyMeshIndex() const { return mesh_index_.get(); }
  const QString& anatomyMeshPath() const { return mesh_path_; }

  /// Adds a landmark pair (mesh frame, tracker frame). False with a reason for a non-finite point.
  bool addRegistrationPair(const Eigen::Vector3d& mesh_point_mm, const Eigen::Vector3d& tracker_point_mm,
                           QString* error = nullptr);
  /// Pairs `mesh_point_mm` with the tip where it is now (currentTipForRegistration()).
  bool addRegistrationPairAtTip(const Eigen::Vector3d& mesh_point_mm, QString* error = nullptr);
  void removeRegistrationPair(std::size_t index);
  void clearRegistrationPairs();
  const std::vector<RegistrationPair>& registrationPairs() const { return pairs_; }
  /// Fits T_tracker_mesh to the pairs (anatomy::registerPairedPoints, moving = mesh points,
  /// fixed = tracker points). Needs a mesh and at least 3 non-collinear pairs. On success the
  /// mesh is moved into the tracker frame and re-indexed, and the registration is recorded into
  /// the live session ("anatomy.registration_text", "anatomy.fre_mm").
  std::optional<anatomy::RigidRegistration> registerAnatomy(QString* error = nullptr);
  const std::optional<anatomy::RigidRegistration>& anatomyRegistration() const { return registration_; }
  /// True while the pairs are the ones the registration was fitted to (its residuals_mm are
  /// theirs, in order); a pair added or removed since makes it false until the next register.
  bool registrationFitsPairs() const { return registration_ && registration_fits_pairs_; }
  /// The fiducial registration error of the current registration (mm).
  std::optional<double> anatomyFre_mm() const;
  /// The registered mesh in the tracker frame and its index; nullptr before a registration.
  const anatomy::TriangleMesh* registeredMesh() const { return registered_index_ ? &registered_index_->mesh() : nullptr; }
  const anatomy::MeshIndex* registeredMeshIndex() const { return registered_index_.get(); }
  /// The tracked tip O6 to pair with a mesh landmark: tip_mm() of the live console; nullopt
  /// during playback (a recorded tip is not where the catheter touches now) or when not tracked.
  std::optional<Eigen::Vector3d> currentTipForRegistration() const;

  /// Views call this after each repaint, plots after each refresh (render-rate counters).
  void notifyViewRendered();
  void notifyPlotsRefreshed();

 public slots:
  /// Connect: starts the stack (idempotent).
  void connectLab();
  /// STOP from any source: takes effect in the caller's thread before this returns.
  void stop(const QString& source = QStringLiteral("operator"));
  void resume();
  void acknowledge();
  void home();
  void resetTracker();
  /// Stops (false) or restarts (true) the tracker's tracking; refused during playback.
  void setTracking(bool on);
  void resetRobot();
  void setMode(control::NavMode mode);
  void setTargetChoice(TargetChoice choice);
  void setManualTarget(const Eigen::Vector3d& target_mm, TargetChoice how);
  /// Automatic navigation to the current target (switches to automatic mode first if needed).
  void navigate(bool on_tissue);
  void finishTask();
  void submit(const app::NavRequest& request);
  void markUndoStart();
  void startUndo();
  /// One GUI tick (public so that tests can drive it without the timer).
  void tick();
  void playbackPlay();
  void playbackPause();
  /// Absolute session time (clamped to the recording); the snapshot is published at once.
  void playbackSeek(double t_s);
  void playbackSetSpeed(double speed);
  /// One tracker frame forward (+1) or back (−1); pauses.
  void playbackStepFrame(int direction);

 signals:
  /// A new snapshot (every tick that read one). Panels update from it.
  void snapshotUpdated(const cathnav::app::AppSnapshot& snapshot);
  /// The counters, about four times a second.
  void perfUpdated(const cathnav::ui::ConsolePerf& perf);
  void targetChanged();
  /// Something the operator did was refused or needs saying (shown in the status bar).
  void operatorMessage(const QString& text);
  void labConnected();
  /// STOP went out (the GUI flashes the STOP button).
  void stopIssued(const QString& source);
  void playbackOpened(const QString& path);
  void playbackClosed();
  /// The playback position or play state changed (absolute session time).
  void playbackPositionChanged(double position_s);
  /// The playback jumped back in time: time-series views start again from here.
  void playbackRewound();
  /// The anatomy mesh, its pairs or its registration changed.
  void anatomyChanged();

 private:
  double now_s() const;
  void writePerfLog(double now);
  bool refusedInPlayback(const char* what);
  /// Publishes the snapshot at the transport's position (when the frame changed, the display
  /// period passed, or `force`).
  void publishPlayback(bool force);
  /// A metadata key into the live session (the stack's sink; nothing when not recording).
  void recordMeta(const std::string& key, const std::string& value);

  CathLab& lab_;
  QTimer timer_;
  QElapsedTimer since_start_;
  app::AppSnapshot latest_;
  bool has_snapshot_ = false;

  TargetChoice target_choice_ = TargetChoice::ReferenceSensor;
  Eigen::Vector3d manual_target_mm_ = Eigen::Vector3d::Zero();
  bool have_manual_target_ = false;

  RateMeter render_meter_, plot_meter_, tick_meter_;
  std::uint64_t ticks_ = 0, busy_ticks_ = 0;
  double last_tick_ms_ = 0.0, max_tick_ms_ = 0.0;
  std::uint64_t last_frames_published_ = 0;
  std::uint32_t last_frame_number_ = 0;
  bool have_frame_number_ = false;
  std::uint64_t frames_not_displayed_ = 0;
  double last_perf_emit_s_ = -1.0;
  double display_period_s_ = 0.025;
  double last_emit_s_ = -1.0;
  std::uint64_t last_frame_seq_ = 0;

  SteadyClock steady_clock_;
  const Clock* playback_clock_ = &steady_clock_;
  std::unique_ptr<SessionPlayback> playback_;
  std::unique_ptr<PlaybackTransport> transport_;
  std::optional<std::size_t> playback_frame_index_;
  double playback_last_position_s_ = 0.0;
  double playback_last_emit_s_ = -1.0;
  bool playback_last_playing_ = false;

  std::unique_ptr<anatomy::MeshIndex> mesh_index_;        // mesh frame
  QString mesh_path_;
  std::vector<RegistrationPair> pairs_;
  std::optional<anatomy::RigidRegistration> registration_;
  std::unique_ptr<anatomy::MeshIndex> registered_index_;  // tracker frame
  bool registration_fits_pairs_ = false;

  QFile perf_file_;
  double perf_log_interval_s_ = 10.0;
  double last_perf_log_s_ = 0.0;
};

}  // namespace cathnav::ui
