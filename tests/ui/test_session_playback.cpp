// Playback of a recorded session: the pure logic (SessionPlayback, PlaybackTransport) on a small
// session each test records itself with the real SessionRecorder, and the console in playback
// (Qt's offscreen platform): read-outs show the recorded values, robot controls are disabled,
// bad files are refused with a message. Play is driven by a VirtualClock: no sleeps.
#include <QAbstractButton>
#include <QDockWidget>
#include <QLabel>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QTableWidget>
#include <QTest>

#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <fstream>
#include <memory>
#include <string>

#include <sqlite3.h>
#include <unistd.h>

#include <sstream>
#include <gtest/gtest.h>

#include "cathnav/app/session_cycle.hpp"
#include "cathnav/common/clock.hpp"
#include "cathnav/model/calibration.hpp"
#include "cathnav/session/recorder.hpp"
#include "cathnav/ui/cath_lab.hpp"
#include "cathnav/ui/console.hpp"
#include "cathnav/ui/input_panel.hpp"
#include "cathnav/ui/main_window.hpp"
#include "cathnav/ui/navigation_panel.hpp"
#include "cathnav/ui/playback_bar.hpp"
#include "cathnav/ui/plots_panel.hpp"
#include "cathnav/ui/robot_panel.hpp"
#include "cathnav/ui/scenario_panel.hpp"
#include "cathnav/ui/session_playback.hpp"
#include "cathnav/ui/ui_style.hpp"
#include "ui_test_support.hpp"

namespace cathnav::ui {
namespace {

namespace fs = std::filesystem;

// ---- the recorded session ---------------------------------------------------------------------

constexpr double kT0 = 10.0;        // the recording's clock does not start at 0
constexpr double kPeriod = 0.025;   // 40 Hz
constexpr int kFrames = 40;
constexpr std::int64_t kFirstFrameNumber = 100;
constexpr int kMissingTipFrame = 20;  // the tip coil reports MISSING in this frame

double frameTime(int k) { return kT0 + kPeriod * k; }
double cycleTime(int k) { return frameTime(k) + 0.001; }
Eigen::Vector3d basePosition() { return {0.0, 0.0, -200.0}; }
Eigen::Vector3d tipPosition(int k) { return {1.0 * k, 2.0, -150.0}; }
Eigen::Vector3d referencePosition() { return {30.0, 10.0, -160.0}; }
double recordedDistance(int k) { return 30.0 - 0.5 * k; }

model::CalibrationVectors recordedCalibration() {
  model::CalibrationVectors c;
  c.v1_sensor = {0.0, 0.0, 5.0};
  c.v4_sensor = {0.0, 0.0, -8.0};
  c.v6_sensor = {0.0, 0.0, -20.0};
  return c;
}

std::string uniquePath(const std::string& stem) {
  static int counter = 0;
  const fs::path p = fs::temp_directory_path() /
                     ("cathnav-playback-" + std::to_string(::getpid()) + "-" + std::to_string(++counter) + "-" + stem);
  fs::remove(p);
  fs::remove(p.string() + "-wal");
  fs::remove(p.string() + "-shm");
  return p.string();
}

/// Records the test session: 40 frames at 40 Hz from t = 10 s, a control cycle 1 ms after each,
/// three navigator states, stage positions, three moves and a halt, one event (written the way
/// app::SessionSink writes the fault log).
std::string recordSession(const std::string& config_text = {}) {
  const std::string path = uniquePath("session.cathnav");
  session::SessionInfo info;
  info.software_version = "test";
  info.config_text = config_text;
  info.calibration_text = app::calibrationText(recordedCalibration());
  info.extra["session.kind"] = "navigation";
  session::SessionRecorder rec(path, info);
  for (int k = 0; k < kFrames; ++k) {
    session::TrackerFrameRecord f;
    f.frame_number = kFirstFrameNumber + k;
    f.t_s = frameTime(k);
    const std::array<Eigen::Vector3d, 3> pos{basePosition(), tipPosition(k), referencePosition()};
    for (int i = 0; i < 3; ++i) {
      session::SensorSample s;
      s.port = i + 1;
      s.status = (i == 1 && k == kMissingTipFrame) ? session::SensorStatus::Missing : session::SensorStatus::Ok;
      s.position_mm = pos[i];
      s.rms_error = 0.1 + 0.01 * i;
      f.sensors.push_back(s);
    }
    EXPECT_TRUE(rec.tryPush(f));
    session::ControlCycleRecord c;
    c.t_s = cycleTime(k);
    c.frame_number = f.frame_number;
    c.q_a = {0.5 * k, 0.01 * k, 1.5};
    c.residual_mm = 0.25;
    c.delta_q_d = {0.5, 0.01, 0.0};
    c.target_o1_mm = {1.0, 2.0, 3.0};
    c.target_distance_mm = recordedDistance(k);
    EXPECT_TRUE(rec.tryPush(c));
    if (k % 5 == 0) {
      EXPECT_TRUE(rec.tryPush(session::StagePositionRecord{frameTime(k), "vxm", 2.0 * k, 3.0 * k, -1.0 * k}));
    }
    if (k % 10 == 0) {
      EXPECT_TRUE(rec.tryPush(session::StagePositionRecord{frameTime(k), "encoder", 2.0 * k + 0.1, 0.0, 0.0}));
    }
  }
  EXPECT_TRUE(rec.tryPush(session::NavigatorStateRecord{kT0, "Idle", ""}));
  EXPECT_TRUE(rec.tryPush(session::NavigatorStateRecord{10.3, "Navigating", "heading for the target"}));
  EXPECT_TRUE(rec.tryPush(session::NavigatorStateRecord{10.8, "Holding", "at the target"}));
  EXPECT_TRUE(rec.tryPush(session::MotionCommandRecord{10.31, 1, 1.0, 0.0, 0.0, "C,I1M100,R"}));
  EXPECT_TRUE(rec.tryPush(session::MotionCommandRecord{10.5, 2, 2.0, 0.0, 0.0, "C,I1M100,R"}));
  EXPECT_TRUE(rec.tryPush(session::MotionCommandRecord{10.7, 3, 3.0, 0.0, 0.0, "C,I1M100,R"}));
  EXPECT_TRUE(rec.tryPush(session::MotionCommandRecord{10.9, 0, NAN, NAN, NAN, "K"}));
  EXPECT_TRUE(rec.tryPush(session::FaultRecord{10.4, app::eventSourceName(app::EventSource::Safety),
                                                app::eventCodeName(app::EventCode::StopRequested),
                                                "warning: STOP from the test"}));
  rec.close();
  return path;
}

class RecordedSession : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { path_ = new std::string(recordSession()); }
  static void TearDownTestSuite() {
    fs::remove(*path_);
    delete path_;
    path_ = nullptr;
  }
  static std::string* path_;
};
std::string* RecordedSession::path_ = nullptr;

// ---- SessionPlayback --------------------------------------------------------------------------

TEST_F(RecordedSession, SpanRunsFromTheFirstToTheLastRecord) {
  const SessionPlayback pb = SessionPlayback::open(*path_);
  EXPECT_NEAR(pb.start_s(), kT0, 1e-12);
  EXPECT_NEAR(pb.end_s(), cycleTime(kFrames - 1), 1e-12);
  EXPECT_EQ(pb.frameCount(), static_cast<std::size_t>(kFrames));
  ASSERT_TRUE(pb.calibration().has_value());
  EXPECT_NEAR((pb.calibration()->v6_sensor - recordedCalibration().v6_sensor).norm(), 0.0, 1e-12);
}

TEST_F(RecordedSession, SeekShowsTheLatestFrameAtOrBeforeTheTime) {
  const SessionPlayback pb = SessionPlayback::open(*path_);
  // Before the first frame: nothing to show.
  EXPECT_EQ(pb.frameAt(kT0 - 0.001), nullptr);
  EXPECT_FALSE(pb.snapshotAt(kT0 - 1.0).has_frame);
  // Exactly at a frame, and between two frames (the earlier one is what the console had).
  for (int k : {0, 7, 21}) {
    ASSERT_NE(pb.frameAt(frameTime(k)), nullptr);
    EXPECT_EQ(pb.frameAt(frameTime(k))->frame_number, kFirstFrameNumber + k);
    EXPECT_EQ(pb.frameAt(frameTime(k) + 0.6 * kPeriod)->frame_number, kFirstFrameNumber + k);
    EXPECT_EQ(pb.frameAt(frameTime(k + 1) - 1e-6)->frame_number, kFirstFrameNumber + k);
  }
  // After the last: the last frame stays.
  EXPECT_EQ(pb.frameAt(kT0 + 100.0)->frame_number, kFirstFrameNumber + kFrames - 1);

  const app::AppSnapshot s = pb.snapshotAt(frameTime(7) + 0.01);
  ASSERT_TRUE(s.has_frame);
  EXPECT_EQ(s.frame.frame_number, static_cast<std::uint32_t>(kFirstFrameNumber + 7));
  EXPECT_NEAR(s.frame.received_s, frameTime(7), 1e-12);
  const auto tip = s.frame.usablePose(app::SensorRole::Tip);
  ASSERT_TRUE(tip.has_value());
  EXPECT_NEAR((tip->position_mm - tipPosition(7)).norm(), 0.0, 1e-9);
  EXPECT_EQ(s.frame.sensor(app::SensorRole::Reference).port_handle, 3);
  EXPECT_NEAR(s.frame.sensor(app::SensorRole::Reference).rms_error, 0.12, 1e-12);
  EXPECT_EQ(s.tracker.health.frames_published, 8u);
}

TEST_F(RecordedSession, AMissingCoilIsShownMissingWithoutAPose) {
  const SessionPlayback pb = SessionPlayback::open(*path_);
  const app::AppSnapshot s = pb.snapshotAt(frameTime(kMissingTipFrame));
  EXPECT_EQ(s.frame.sensor(app::SensorRole::Tip).status, app::SensorStatus::Missing);
  EXPECT_FALSE(s.frame.usablePose(app::SensorRole::Tip).has_value());
  EXPECT_TRUE(s.frame.usablePose(app::SensorRole::Base).has_value());
}

TEST_F(RecordedSession, NavigatorStateCycleRobotAndEventsAreTheRecordedOnes) {
  const SessionPlayback pb = SessionPlayback::open(*path_);
  // Before the first move and in Idle.
  app::AppSnapshot s = pb.snapshotAt(10.1);
  EXPECT_EQ(s.control.nav.state, control::NavState::Idle);
  EXPECT_EQ(s.control.nav.moves_issued, 0u);
  EXPECT_TRUE(s.recent_events.empty());

  s = pb.snapshotAt(10.55);
  EXPECT_EQ(s.control.nav.state, control::NavState::Navigating);
  EXPECT_EQ(s.control.nav_state, "Navigating");
  EXPECT_EQ(s.control.nav.message, "heading for the target");
  EXPECT_EQ(s.control.nav.moves_issued, 2u);
  // The cycle of frame 21 (t = 10.526) is the latest at 10.55.
  ASSERT_TRUE(s.control.nav.estimate_valid);
  EXPECT_NEAR(s.control.nav.q_a.d1_mm, 0.5 * 21, 1e-12);
  EXPECT_NEAR(s.control.nav.q_a.theta2_rad, 0.01 * 21, 1e-12);
  EXPECT_NEAR(s.control.nav.distance_mm, recordedDistance(21), 1e-12);
  EXPECT_EQ(s.control.nav.task, control::NavTask::Automatic);
  EXPECT_EQ(s.control.nav.mode, control::NavMode::Automatic);
  // Stage positions: the vxm row of frame 20, the encoder row of frame 20.
  EXPECT_NEAR(s.robot.commanded.travel_mm, 40.0, 1e-12);
  EXPECT_NEAR(s.robot.commanded.twist_deg, 60.0, 1e-12);
  EXPECT_NEAR(s.robot.commanded.knob_deg, -20.0, 1e-12);
  ASSERT_TRUE(s.control.encoder.present);
  EXPECT_NEAR(s.control.encoder.position.travel_mm, 40.1, 1e-12);
  ASSERT_EQ(s.recent_events.size(), 1u);
  EXPECT_EQ(s.recent_events[0].code, app::EventCode::StopRequested);
  EXPECT_EQ(s.recent_events[0].source, app::EventSource::Safety);
  EXPECT_EQ(s.recent_events[0].severity, app::EventSeverity::Warning);
  EXPECT_EQ(s.recent_events[0].message, "STOP from the test");

  // The halt (command id 0) is not a move.
  s = pb.snapshotAt(11.0);
  EXPECT_EQ(s.control.nav.state, control::NavState::Holding);
  EXPECT_EQ(s.control.nav.moves_issued, 3u);
}

TEST_F(RecordedSession, StepFrameMovesToTheNeighbouringFrames) {
  const SessionPlayback pb = SessionPlayback::open(*path_);
  EXPECT_NEAR(pb.nextFrameTime_s(frameTime(3)), frameTime(4), 1e-12);
  EXPECT_NEAR(pb.nextFrameTime_s(frameTime(3) + 0.01), frameTime(4), 1e-12);
  EXPECT_NEAR(pb.nextFrameTime_s(kT0 - 5.0), frameTime(0), 1e-12);
  EXPECT_NEAR(pb.nextFrameTime_s(frameTime(kFrames - 1) + 0.0005), frameTime(kFrames - 1) + 0.0005, 1e-12);
  EXPECT_NEAR(pb.previousFrameTime_s(frameTime(3)), frameTime(2), 1e-12);
  EXPECT_NEAR(pb.previousFrameTime_s(frameTime(3) + 0.01), frameTime(2), 1e-12);
  EXPECT_NEAR(pb.previousFrameTime_s(frameTime(0)), frameTime(0), 1e-12);
}

TEST(SessionPlaybackErrors, AFileThatIsNotASessionIsAClearError) {
  const std::string path = uniquePath("notes.cathnav");
  std::ofstream(path) << "this is a text file, not a recorded session\n";
  try {
    (void)SessionPlayback::open(path);
    ADD_FAILURE() << "opened a text file as a session";
  } catch (const session::SessionError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  fs::remove(path);
  EXPECT_THROW((void)SessionPlayback::open(uniquePath("absent.cathnav")), session::SessionError);
}

/// A session whose meta says it was written in a newer format.
std::string recordNewerSchemaSession() {
  const std::string path = recordSession();
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  EXPECT_EQ(sqlite3_exec(db, "UPDATE meta SET value = '2' WHERE key = 'format_version'", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  return path;
}

TEST(SessionPlaybackErrors, ASessionFromANewerFormatIsRefusedWithItsVersion) {
  const std::string path = recordNewerSchemaSession();
  try {
    (void)SessionPlayback::open(path);
    ADD_FAILURE() << "opened a format-2 session";
  } catch (const session::SessionError& e) {
    EXPECT_NE(std::string(e.what()).find("format version 2"), std::string::npos) << e.what();
  }
  fs::remove(path);
}

TEST(SessionPlaybackErrors, AnEmptySessionHasNothingToPlay) {
  const std::string path = uniquePath("empty.cathnav");
  { session::SessionRecorder rec(path, session::SessionInfo{}); }
  EXPECT_THROW((void)SessionPlayback::open(path), session::SessionError);
  fs::remove(path);
}

// ---- PlaybackTransport ------------------------------------------------------------------------

TEST(PlaybackTransport, PlayAdvancesWithTheInjectedClockAtTheChosenSpeed) {
  VirtualClock clock(1000.0);
  PlaybackTransport t(10.0, 12.0);
  EXPECT_FALSE(t.playing());
  EXPECT_DOUBLE_EQ(t.position_s(clock.now_s()), 10.0);
  clock.advance(5.0);  // paused: time does not move
  EXPECT_DOUBLE_EQ(t.position_s(clock.now_s()), 10.0);

  t.play(clock.now_s());
  clock.advance(0.5);
  EXPECT_NEAR(t.position_s(clock.now_s()), 10.5, 1e-9);
  t.setSpeed(4.0, clock.now_s());
  clock.advance(0.1);
  EXPECT_NEAR(t.position_s(clock.now_s()), 10.9, 1e-9);
  t.setSpeed(0.25, clock.now_s());
  clock.advance(0.4);
  EXPECT_NEAR(t.position_s(clock.now_s()), 11.0, 1e-9);
  t.pause(clock.now_s());
  clock.advance(3.0);
  EXPECT_NEAR(t.position_s(clock.now_s()), 11.0, 1e-9);
}

TEST(PlaybackTransport, StopsAtTheEndAndPlayStartsAgainFromTheBeginning) {
  VirtualClock clock;
  PlaybackTransport t(10.0, 12.0);
  t.setSpeed(8.0, clock.now_s());
  t.play(clock.now_s());
  clock.advance(1.0);  // 8 s of session time asked, 2 s available
  EXPECT_NEAR(t.update(clock.now_s()), 12.0, 1e-9);
  EXPECT_FALSE(t.playing());
  clock.advance(1.0);
  EXPECT_NEAR(t.position_s(clock.now_s()), 12.0, 1e-9);
  t.play(clock.now_s());
  EXPECT_NEAR(t.position_s(clock.now_s()), 10.0, 1e-9);
}

TEST(PlaybackTransport, SeekIsClampedAndKeepsPlaying) {
  VirtualClock clock;
  PlaybackTransport t(10.0, 12.0);
  t.seek(5.0, clock.now_s());
  EXPECT_DOUBLE_EQ(t.position_s(clock.now_s()), 10.0);
  t.seek(50.0, clock.now_s());
  EXPECT_DOUBLE_EQ(t.position_s(clock.now_s()), 12.0);
  t.seek(11.0, clock.now_s());
  t.play(clock.now_s());
  t.seek(10.5, clock.now_s());
  clock.advance(0.25);
  EXPECT_TRUE(t.playing());
  EXPECT_NEAR(t.position_s(clock.now_s()), 10.75, 1e-9);
}

TEST(PlaybackTransport, ASpeedOutsideTheRangeIsRefused) {
  PlaybackTransport t(0.0, 1.0);
  EXPECT_THROW(t.setSpeed(0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(t.setSpeed(1000.0, 0.0), std::invalid_argument);
  EXPECT_THROW(t.setSpeed(NAN, 0.0), std::invalid_argument);
  EXPECT_DOUBLE_EQ(t.speed(), 1.0);
  EXPECT_THROW(PlaybackTransport(2.0, 1.0), std::invalid_argument);
}

TEST(PlaybackTime, TextIsRelativeToTheSessionStart) { EXPECT_EQ(playbackTimeText(12.5, 10.0, 70.0), "2.50 s / 60.00 s"); }

// ---- the console in playback ------------------------------------------------------------------

using testing::sourceConfig;

class ConsoleInPlayback : public RecordedSession {
 protected:
  void SetUp() override {
    QSettings().clear();
    ASSERT_NO_THROW(lab_ = makeDirectSimulatedCathLab(sourceConfig("cathnav.toml"), sourceConfig("plant/default.toml")));
    console_ = std::make_unique<Console>(*lab_);
    console_->setPlaybackClock(clock_);
    window_ = std::make_unique<MainWindow>(*console_);
    window_->show();
  }
  void TearDown() override {
    window_.reset();
    if (lab_) lab_->shutdown();
    console_.reset();
    lab_.reset();
  }
  template <class W>
  W* find(const char* name) const {
    auto* w = window_->findChild<W*>(QString::fromLatin1(name));
    EXPECT_NE(w, nullptr) << name;
    return w;
  }
  QString tipCell(int column) const {
    return find<QTableWidget>("trackingTable")->item(static_cast<int>(app::SensorRole::Tip), column)->text();
  }

  VirtualClock clock_{500.0};
  std::unique_ptr<CathLab> lab_;
  std::unique_ptr<Console> console_;
  std::unique_ptr<MainWindow> window_;
};

constexpr int kColX = 3;  // tracking table: sensor, port, status, x, y, z, axis, rms

TEST_F(ConsoleInPlayback, SeekShowsTheRecordedFrameStateAndDistance) {
  ASSERT_TRUE(window_->openPlaybackFile(QString::fromStdString(*path_))) << window_->statusMessageText().toStdString();
  EXPECT_TRUE(console_->inPlayback());
  EXPECT_TRUE(window_->playbackBar()->isVisible());

  const int k = 25;
  console_->playbackSeek(frameTime(k) + 0.01);
  EXPECT_EQ(tipCell(kColX), formatMm(tipPosition(k).x(), 1));
  EXPECT_TRUE(window_->navigationPanel()->stateText().startsWith(QStringLiteral("Navigating"))) << window_->navigationPanel()->stateText().toStdString();
  EXPECT_EQ(window_->navigationPanel()->messageText(), QStringLiteral("heading for the target"));
  // |reference − O6| with the recorded calibration (identity orientations: O6 = S2 + v6).
  const double d = (referencePosition() - (tipPosition(k) + recordedCalibration().v6_sensor)).norm();
  EXPECT_EQ(find<QLabel>("topDistance")->text(), QStringLiteral("%1 mm").arg(d, 0, 'f', 1));
  EXPECT_TRUE(window_->playbackBar()->timeText().startsWith(QStringLiteral("%1 s / ").arg(frameTime(k) + 0.01 - kT0, 0, 'f', 2)))
      << window_->playbackBar()->timeText().toStdString();
  EXPECT_EQ(window_->playbackBar()->slider()->value(), static_cast<int>(std::lround((frameTime(k) + 0.01 - kT0) * 1e3)));

  // After the last frame the last one stays on show.
  console_->playbackSeek(console_->playback()->end_s() + 5.0);
  EXPECT_EQ(tipCell(kColX), formatMm(tipPosition(kFrames - 1).x(), 1));
  EXPECT_TRUE(window_->navigationPanel()->stateText().startsWith(QStringLiteral("Holding")));
}

TEST_F(ConsoleInPlayback, PlayAdvancesTheReadOutsWithTheClockAndStepFrameMovesOneFrame) {
  ASSERT_TRUE(window_->openPlaybackFile(QString::fromStdString(*path_)));
  EXPECT_EQ(tipCell(kColX), formatMm(tipPosition(0).x(), 1));
  console_->playbackSetSpeed(2.0);
  console_->playbackPlay();
  clock_.advance(0.11);  // 0.22 s of session time: frame 8 (at 0.200 s; frame 9 is at 0.225 s)
  console_->tick();
  EXPECT_EQ(tipCell(kColX), formatMm(tipPosition(8).x(), 1));
  EXPECT_GT(window_->plotsPanel()->pointCount(PlotsPanel::Theta2), 0);

  console_->playbackStepFrame(+1);
  EXPECT_FALSE(console_->transport()->playing());
  EXPECT_EQ(tipCell(kColX), formatMm(tipPosition(9).x(), 1));
  console_->playbackStepFrame(-1);
  console_->playbackStepFrame(-1);
  EXPECT_EQ(tipCell(kColX), formatMm(tipPosition(7).x(), 1));
  // Going back in time starts the plots again.
  EXPECT_LE(window_->plotsPanel()->pointCount(PlotsPanel::Theta2), 1);

  clock_.advance(10.0);  // paused: nothing moves
  console_->tick();
  EXPECT_EQ(tipCell(kColX), formatMm(tipPosition(7).x(), 1));
}

TEST_F(ConsoleInPlayback, RobotControlsAreDisabledAndCommandsRefusedUntilPlaybackCloses) {
  auto* navigate = find<QPushButton>("navigate");
  auto* connect_btn = find<QPushButton>("trackingConnect");
  ASSERT_TRUE(navigate->isEnabled());
  ASSERT_TRUE(window_->openPlaybackFile(QString::fromStdString(*path_)));

  EXPECT_FALSE(navigate->isEnabled());
  EXPECT_FALSE(connect_btn->isEnabled());
  EXPECT_TRUE(navigate->toolTip().contains(QStringLiteral("disabled during playback")));
  for (auto* panel : std::initializer_list<QWidget*>{window_->robotPanel(), window_->scenarioPanel(),
                                                     window_->inputPanel(), window_->navigationPanel()}) {
    const auto buttons = panel->findChildren<QAbstractButton*>();
    ASSERT_FALSE(buttons.isEmpty());
    for (auto* b : buttons) EXPECT_FALSE(b->isEnabled()) << b->text().toStdString();
  }
  bool dock_says_so = false;
  for (auto* d : window_->findChildren<QDockWidget*>())
    if (d->windowTitle() == QStringLiteral("Robot (playback: controls disabled)")) dock_says_so = true;
  EXPECT_TRUE(dock_says_so);
  EXPECT_TRUE(find<QPushButton>("stopButton")->isEnabled());  // STOP stays, whatever the console shows

  // A command that gets through anyway (shortcut, script) is refused, and the lab stays untouched.
  console_->navigate(true);
  EXPECT_TRUE(window_->statusMessageText().contains(QStringLiteral("refused"))) << window_->statusMessageText().toStdString();
  console_->connectLab();
  EXPECT_FALSE(lab_->started());

  window_->closePlayback();
  EXPECT_FALSE(console_->inPlayback());
  EXPECT_FALSE(window_->playbackBar()->isVisible());
  EXPECT_TRUE(navigate->isEnabled());
  EXPECT_TRUE(connect_btn->isEnabled());
  EXPECT_FALSE(navigate->toolTip().contains(QStringLiteral("playback")));
  for (auto* d : window_->findChildren<QDockWidget*>()) EXPECT_FALSE(d->windowTitle().contains(QStringLiteral("playback")));
}

TEST_F(ConsoleInPlayback, WithTheLabConnectedPlaybackHaltsItShowsOnlyTheRecordingAndCloseReturnsToLive) {
  console_->startTimer();
  console_->connectLab();
  ASSERT_TRUE(QTest::qWaitFor([&] { return console_->hasSnapshot() && console_->latest().has_frame; }, 20000));
  const std::uint64_t stops_before = window_->stopsIssued();

  ASSERT_TRUE(window_->openPlaybackFile(QString::fromStdString(*path_)));
  EXPECT_EQ(window_->stopsIssued(), stops_before + 1);  // the robot is halted before the console looks away
  // The lab keeps running, but for 300 ms of ticks the panels see only the recorded frames.
  QTest::qWait(300);
  const auto n = console_->latest().frame.frame_number;
  EXPECT_GE(n, static_cast<std::uint32_t>(kFirstFrameNumber));
  EXPECT_LT(n, static_cast<std::uint32_t>(kFirstFrameNumber + kFrames));
  EXPECT_NEAR(console_->latest().frame.received_s, kT0, 1e-9);  // paused at the start

  window_->closePlayback();
  ASSERT_TRUE(QTest::qWaitFor([&] { return console_->hasSnapshot() && console_->latest().has_frame; }, 5000));
  EXPECT_GT(std::abs(console_->latest().frame.received_s - kT0), 1e-3);  // a live frame again
  EXPECT_TRUE(find<QPushButton>("navigate")->isEnabled());
  console_->stopTimer();
}

TEST_F(ConsoleInPlayback, ABadFileIsAMessageAndTheConsoleStaysLive) {
  const std::string text = uniquePath("not-a-session.cathnav");
  std::ofstream(text) << "hello\n";
  EXPECT_FALSE(window_->openPlaybackFile(QString::fromStdString(text)));
  EXPECT_FALSE(console_->inPlayback());
  EXPECT_TRUE(window_->statusMessageText().startsWith(QStringLiteral("cannot play back"))) << window_->statusMessageText().toStdString();
  EXPECT_TRUE(find<QPushButton>("navigate")->isEnabled());
  fs::remove(text);

  const std::string newer = recordNewerSchemaSession();
  EXPECT_FALSE(window_->openPlaybackFile(QString::fromStdString(newer)));
  EXPECT_TRUE(window_->statusMessageText().contains(QStringLiteral("format version 2"))) << window_->statusMessageText().toStdString();
  EXPECT_FALSE(window_->playbackBar()->isVisible());
  fs::remove(newer);
}


// ---- the session's own configuration ------------------------------------------------------

std::string shippedConfigText() { return testing::fileText(sourceConfig("cathnav.toml")); }

TEST(SessionPlaybackConfig, ASessionWithoutAConfigurationSaysSoAndHasNone) {
  const std::string path = recordSession();
  const SessionPlayback pb = SessionPlayback::open(path);
  EXPECT_FALSE(pb.config().has_value());
  EXPECT_NE(pb.configError().find("no configuration"), std::string::npos) << pb.configError();
  fs::remove(path);
}

TEST(SessionPlaybackConfig, AnInvalidRecordedConfigurationIsReportedNotUsed) {
  std::string text = shippedConfigText();
  const auto at = text.find("stale_after_s = 0.1");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, std::string("stale_after_s = 0.1").size(), "stale_after_s = -1");
  const std::string path = recordSession(text);
  const SessionPlayback pb = SessionPlayback::open(path);
  EXPECT_FALSE(pb.config().has_value());
  EXPECT_NE(pb.configError().find("stale_after_s"), std::string::npos) << pb.configError();
  fs::remove(path);
}

TEST_F(ConsoleInPlayback, DuringPlaybackTheConsoleUsesTheSessionsConfigurationAndAfterItTheLabs) {
  std::string text = shippedConfigText();
  const auto at = text.find("stale_after_s = 0.1");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, std::string("stale_after_s = 0.1").size(), "stale_after_s = 0.2");
  const std::string path = recordSession(text);
  EXPECT_DOUBLE_EQ(console_->config().tracker.stale_after_s, 0.1);
  ASSERT_TRUE(window_->openPlaybackFile(QString::fromStdString(path)));
  ASSERT_TRUE(console_->playback()->config().has_value()) << console_->playback()->configError();
  EXPECT_DOUBLE_EQ(console_->config().tracker.stale_after_s, 0.2);
  console_->closePlayback();
  EXPECT_DOUBLE_EQ(console_->config().tracker.stale_after_s, 0.1);
  fs::remove(path);
}

}  // namespace
}  // namespace cathnav::ui
