// The console driven as an operator would drive it, on the simulated cath lab in real time
// (Qt's offscreen platform). Every wait is a bounded wait on a condition (QTest::qWaitFor),
// never a sleep; the bounds are generous because two cores are shared by the whole CI run.
#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFile>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRadioButton>
#include <QSettings>
#include <QSpinBox>
#include <QElapsedTimer>
#include <QTest>

#include <cmath>
#include <filesystem>
#include <memory>
#include <unistd.h>

#include <gtest/gtest.h>

#include "sanitizer_scale.hpp"

#include "cathnav/config/app_config.hpp"
#include "cathnav/session/analysis.hpp"
#include "cathnav/ui/calibration_wizard.hpp"
#include "cathnav/ui/cath_lab.hpp"
#include "cathnav/ui/console.hpp"
#include "cathnav/ui/main_window.hpp"
#include "cathnav/ui/navigation_panel.hpp"
#include "cathnav/ui/plots_panel.hpp"
#include "cathnav/ui/robot_panel.hpp"
#include "cathnav/ui/scenario_panel.hpp"
#include "cathnav/ui/tracking_panel.hpp"
#include "cathnav/ui/view3d.hpp"
#include "ui_test_support.hpp"

namespace cathnav::ui {
namespace {

namespace fs = std::filesystem;
using testing::sourceConfig;
using testing::fileText;
using testing::TempDir;


/// The console on the lighter simulated cath lab (the app layer's devices straight on the plant):
/// quick to start and with a reconnectable Aurora line. The test at the end runs the console on
/// the lab `cathnav` starts by default, the real drivers on pseudo-terminals.
class ConsoleOnSimulatedLab : public ::testing::Test {
 protected:
  virtual std::unique_ptr<CathLab> makeLab() const {
    return makeDirectSimulatedCathLab(sourceConfig("cathnav.toml"), sourceConfig("plant/default.toml"));
  }
  void SetUp() override {
    QSettings().clear();
    ASSERT_NO_THROW(lab_ = makeLab());
    console_ = std::make_unique<Console>(*lab_);
    window_ = std::make_unique<MainWindow>(*console_);
    window_->show();
    console_->startTimer();
  }
  void TearDown() override {
    if (console_) console_->stopTimer();
    window_.reset();
    if (lab_) lab_->shutdown();
    console_.reset();
    lab_.reset();
  }

  /// Waits for the navigator to hold the current automatic goal. A tracker gap longer than the
  /// watchdog's 100 ms (a loaded CI machine) halts automatic navigation until the operator
  /// resumes: the test does what the banner tells the operator, and counts it.
  bool waitUntilHoldingAutomatic(int timeout_ms, int* resumes) {
    return QTest::qWaitFor(
        [&] {
          if (snap().control.safety == app::SafetyState::AwaitingResume && snap().control.safety_reason.find("press Resume") != std::string::npos) {
            ++*resumes;
            QTest::mouseClick(find<QPushButton>("resume"), Qt::LeftButton);
          }
          const auto& nav = snap().control.nav;
          return nav.task == control::NavTask::Automatic && nav.state == control::NavState::Holding;
        },
        timeout_ms);
  }

  template <class T>
  T* find(const char* name) const {
    T* w = window_->findChild<T*>(QString::fromLatin1(name));
    EXPECT_NE(w, nullptr) << name;
    return w;
  }
  const app::AppSnapshot& snap() const { return console_->latest(); }

  /// The live tip and its distance to the target, when the latest frame is fresh and has both
  /// coils and a target; false (outputs untouched) otherwise.
  bool readLive(Eigen::Vector3d* tip, double* distance) const {
    const auto t = console_->tip_mm();
    const auto target = console_->currentTarget_mm();
    if (!t || !target) return false;
    *tip = *t;
    *distance = (*target - *t).norm();
    return true;
  }

  /// Connect from the tracking panel, then wait for a homed, idle robot and a tracked shaft.
  void connectAndWaitReady() {
    QTest::mouseClick(find<QPushButton>("trackingConnect"), Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor(
        [&] {
          return console_->hasSnapshot() && snap().robot.homed && snap().robot.activity == app::RobotActivity::Idle &&
                 console_->tip_mm().has_value() && snap().control.safety == app::SafetyState::Normal;
        },
        15000))
        << "robot homed " << snap().robot.homed << ", safety " << app::safetyStateName(snap().control.safety) << ": "
        << snap().control.safety_reason;
  }

  /// Places the reference coil on a landmark through the navigation panel's list.
  void chooseLandmark(int index) {
    auto* combo = find<QComboBox>("simLandmark");
    ASSERT_GT(combo->count(), index);
    combo->setCurrentIndex(index);
    ASSERT_EQ(lab_->referenceLandmark(), combo->itemText(index).toStdString());
  }

  std::unique_ptr<CathLab> lab_;
  std::unique_ptr<Console> console_;
  std::unique_ptr<MainWindow> window_;
};

TEST_F(ConsoleOnSimulatedLab, NavigateMovesTheCatheterToTheLandmarkAndThePlotsReceiveData) {
  connectAndWaitReady();
  chooseLandmark(1);
  // The reference coil's new place shows as the target; wait for a frame that carries it.
  // Freshness is judged against the lab clock, so read tip and distance together in one look.
  Eigen::Vector3d tip_before;
  double distance_before = 0.0;
  ASSERT_TRUE(QTest::qWaitFor([&] { return readLive(&tip_before, &distance_before); }, 2000));
  ASSERT_GT(distance_before, 5.0) << "the landmark must be away from the start pose for this test to mean anything";

  const std::uint64_t moves_before = snap().control.nav.moves_issued;
  QTest::mouseClick(find<QPushButton>("navigate"), Qt::LeftButton);
  int resumes = 0;
  const bool arrived = waitUntilHoldingAutomatic(90000, &resumes);
  ASSERT_TRUE(arrived) << "state " << control::navStateName(snap().control.nav.state) << ", message: " << snap().control.nav.message
                       << ", safety: " << snap().control.safety_reason << ", resumes: " << resumes;
  RecordProperty("operator_resumes", resumes);
  EXPECT_EQ(snap().control.nav.mode, control::NavMode::Automatic);
  // The navigator's heart-cycle mean distance is what Holding keeps: arrival is within
  // arrival_tolerance_mm (0.8), or on tissue after max_fine_moves within contact_tolerance_mm
  // (1.6), and holding corrects beyond hold_tolerance_mm (1.6). The live tip is near the coil
  // (the coil sways a few mm with the heart).
  EXPECT_LE(snap().control.nav.distance_mm, 1.6 + 1e-9);
  // The simulated tracker drops the odd frame (a missing coil) and, on a loaded machine, the
  // snapshot can briefly be older than the stale limit: either hides the live distance, as it
  // should. Wait (bounded) for the next fresh frame with both coils, then read it once.
  Eigen::Vector3d tip_after;
  double live_after = 0.0;
  ASSERT_TRUE(QTest::qWaitFor([&] { return readLive(&tip_after, &live_after); }, 3000))
      << "no fresh frame with both coils within 3 s of arrival";
  EXPECT_LT(live_after, 8.0);
  EXPECT_GT((tip_after - tip_before).norm(), 3.0);
  // The panel says so in words, and the stopwatch stopped when the navigator started holding.
  EXPECT_TRUE(window_->navigationPanel()->stateText().startsWith(QStringLiteral("Holding")));
  EXPECT_FALSE(window_->navigationPanel()->stopwatchRunning());
  EXPECT_GT(window_->navigationPanel()->stopwatchSeconds(), 0.1);
  EXPECT_EQ(window_->navigationPanel()->progressPercent(), 100);
  // The landmark lies on the wall: the panel says how the tip touches it, from the beat's band
  // of the arriving look. Under a sanitizer on a loaded machine a look can get too few frames
  // with the reference coil for a band (one CI run, ASan); the navigator then has no contact
  // reading, and the panel says nothing rather than guess.
  const control::NavStatus at_hold = snap().control.nav;
  if (at_hold.wall_contact == control::WallContact::Unknown) {
    EXPECT_TRUE(test_scale::kSanitizedBuild) << "no band measured by the arriving look: " << at_hold.message;
    EXPECT_TRUE(QTest::qWaitFor([&] { return window_->navigationPanel()->wallContactText().isEmpty(); }, 2000))
        << window_->navigationPanel()->wallContactText().toStdString();
  } else {
    EXPECT_TRUE(QTest::qWaitFor(
        [&] { return window_->navigationPanel()->wallContactText().startsWith(QStringLiteral("wall: ")); }, 2000))
        << control::wallContactName(at_hold.wall_contact) << ": "
        << window_->navigationPanel()->wallContactText().toStdString();
  }
  // The maps it planned on: the shipped config's dead zone (10°) unless the search moved it, and
  // the chord looks the bending-length identifier took on the way (navigating, not touching).
  // The panel shows the status of its last refresh: wait (bounded) for one after the snapshot.
  const auto mapsShown = [&](const control::NavStatus& n) {
    const QString maps = window_->navigationPanel()->mapsText();
    return maps.startsWith(QStringLiteral("maps: knob dead zone %1°").arg(n.knob_dead_zone_deg, 0, 'f', 1)) &&
           maps.contains(QStringLiteral("L %1 mm (%2 looks)")
                             .arg(n.bending_length_mm, 0, 'f', 1)
                             .arg(static_cast<qulonglong>(n.length_looks))) &&
           maps.contains(QStringLiteral("travel k1 %1, play %2 mm (%3 pairs)")
                             .arg(n.travel_slope, 0, 'f', 3)
                             .arg(n.travel_backlash_mm, 0, 'f', 2)
                             .arg(n.travel_look_pairs));
  };
  EXPECT_TRUE(QTest::qWaitFor([&] { return mapsShown(snap().control.nav); }, 2000))
      << window_->navigationPanel()->mapsText().toStdString();
  const control::NavStatus nav_now = snap().control.nav;
  EXPECT_NEAR(nav_now.knob_dead_zone_deg, 10.0, 6.0 + 1e-9) << "within the shipped search";
  EXPECT_GT(nav_now.length_looks, 0u);

  // Plots: the distance at the tracker rate, the estimate's θ2/θ3, and δq_a vs δq_d per move.
  const PlotsPanel* plots = window_->plotsPanel();
  EXPECT_GT(plots->pointCount(PlotsPanel::DistanceLive), 40);
  EXPECT_GT(plots->pointCount(PlotsPanel::Theta3), 10);
  EXPECT_GT(plots->pointCount(PlotsPanel::DistanceNavigator), 0);
  // δq_a of a move is the change of the estimate up to the next move's decision, so a task
  // reached in one move has no such pair to plot (a faster first move made that happen here).
  const std::uint64_t moves = snap().control.nav.moves_issued - moves_before;
  const int iterations = plots->pointCount(PlotsPanel::DeltaTheta3Desired);
  EXPECT_LE(iterations, static_cast<int>(moves) - 1) << moves << " moves";
  if (moves >= 2) {
    EXPECT_GE(iterations, 1) << moves << " moves";
  }
  EXPECT_EQ(iterations, plots->pointCount(PlotsPanel::DeltaTheta3Actual));
  // The live distance came down from where it started.
  EXPECT_GT(plots->points(PlotsPanel::DistanceLive).front().y(), plots->points(PlotsPanel::DistanceLive).back().y() + 3.0);

  const TempDir tmp;  // a fresh one: a plots.csv of an earlier run cannot stand in for this one's
  const fs::path& dir = tmp.path;
  const QString csv = QString::fromStdString((dir / "plots.csv").string());
  const QString png = QString::fromStdString((dir / "plots.png").string());
  ASSERT_TRUE(window_->plotsPanel()->exportCsv(csv));
  ASSERT_TRUE(window_->plotsPanel()->exportPng(png));
  QFile f(csv);
  ASSERT_TRUE(f.open(QIODevice::ReadOnly));
  const QByteArray text = f.readAll();
  EXPECT_TRUE(text.startsWith("curve,x,y\n"));
  EXPECT_TRUE(text.contains("distance_live_mm,"));
  EXPECT_EQ(text.contains("delta_theta3_desired_deg,"), iterations > 0);
  EXPECT_GT(fs::file_size((dir / "plots.png").string()), 1000u);
}

TEST_F(ConsoleOnSimulatedLab, EscapeStopsTheMovingRobotWhateverHasFocus) {
  connectAndWaitReady();
  // A long motorized move, so that it is surely under way when STOP comes.
  auto* twist = find<QDoubleSpinBox>("robotSetPoint_twist");
  twist->setValue(400.0);
  QTest::mouseClick(find<QPushButton>("robotGo_twist"), Qt::LeftButton);
  ASSERT_TRUE(QTest::qWaitFor([&] { return snap().robot.activity == app::RobotActivity::Moving; }, 5000));

  // Focus sits in a typed-target spin box of another panel; Esc must still stop.
  auto* x = find<QDoubleSpinBox>("targetX");
  x->setFocus();
  QTest::keyClick(x, Qt::Key_Escape);
  EXPECT_EQ(window_->stopsIssued(), 1u);
  // The stop is latched before the next snapshot, and the move is killed at once.
  ASSERT_TRUE(QTest::qWaitFor([&] { return snap().robot.stop_latched && snap().robot.activity == app::RobotActivity::Idle; }, 1000));
  ASSERT_TRUE(QTest::qWaitFor([&] { return snap().control.nav.state == control::NavState::Stopped; }, 1000));
  EXPECT_EQ(snap().control.safety, app::SafetyState::Stopped);
  EXPECT_GE(snap().robot.moves_killed, 1u);
  const double step = console_->config().robot.axis(model::Axis::Twist).unitsPerStep();
  // The encoder is read on its own thread and the snapshot may still hold a reading from just
  // before the kill: take the stop position once the reading has stayed within a step for 150 ms.
  double settled_at = snap().control.encoder.position.twist_deg;
  QElapsedTimer since_change;
  since_change.start();
  ASSERT_TRUE(QTest::qWaitFor(
      [&] {
        const double now_deg = snap().control.encoder.position.twist_deg;
        if (std::abs(now_deg - settled_at) > step) {
          settled_at = now_deg;
          since_change.restart();
        }
        return snap().control.encoder.valid && since_change.elapsed() >= 150;
      },
      2000))
      << "the encoder never settled after STOP: " << snap().control.encoder.position.twist_deg << "°";
  const double stopped_at = snap().control.encoder.position.twist_deg;
  EXPECT_LT(stopped_at, 390.0) << "the move ran to its end: STOP came too late";
  // Nothing moves afterwards: the encoder stays put for half a second (within one motor step).
  EXPECT_FALSE(QTest::qWaitFor([&] { return std::abs(snap().control.encoder.position.twist_deg - stopped_at) > step; }, 500))
      << "the twist moved on to " << snap().control.encoder.position.twist_deg << "° after STOP";
  // The banner tells the operator what to do.
  EXPECT_TRUE(window_->faultBanner()->isVisible());
  EXPECT_TRUE(window_->faultBannerText().contains(QStringLiteral("Resume")));
}

TEST_F(ConsoleOnSimulatedLab, TheStopButtonAndEscapeWorkFromADialog) {
  connectAndWaitReady();
  CalibrationWizard* wizard = window_->openCalibrationWizard();
  auto* eps = wizard->findChild<QDoubleSpinBox*>(QStringLiteral("calibPrecision"));
  ASSERT_NE(eps, nullptr);
  eps->setFocus();
  QTest::keyClick(eps, Qt::Key_Escape);
  EXPECT_EQ(window_->stopsIssued(), 1u);
  QTest::mouseClick(window_->stopButton(), Qt::LeftButton);
  EXPECT_EQ(window_->stopsIssued(), 2u);
  ASSERT_TRUE(QTest::qWaitFor([&] { return snap().control.nav.state == control::NavState::Stopped; }, 1000));
}

TEST_F(ConsoleOnSimulatedLab, ModeSwitchFollowsTheRadioButtons) {
  connectAndWaitReady();
  EXPECT_EQ(snap().control.nav.mode, control::NavMode::Motorized);
  QTest::mouseClick(find<QRadioButton>("modeassisted"), Qt::LeftButton);
  ASSERT_TRUE(QTest::qWaitFor([&] { return snap().control.nav.mode == control::NavMode::Assisted; }, 2000));
  QTest::mouseClick(find<QRadioButton>("modeautomatic"), Qt::LeftButton);
  ASSERT_TRUE(QTest::qWaitFor([&] { return snap().control.nav.mode == control::NavMode::Automatic; }, 2000));
  QTest::mouseClick(find<QRadioButton>("modemotorized"), Qt::LeftButton);
  ASSERT_TRUE(QTest::qWaitFor([&] { return snap().control.nav.mode == control::NavMode::Motorized; }, 2000));
  EXPECT_TRUE(find<QRadioButton>("modemotorized")->isChecked());
}

TEST_F(ConsoleOnSimulatedLab, ClosingTheAuroraLineRaisesTheFaultBannerAndResetAcknowledgeClearIt) {
  connectAndWaitReady();
  // Before the line is closed the banner is clear (a transient warning on a loaded machine, such
  // as one reply timeout re-initialising the tracker, clears within its own recovery time).
  ASSERT_TRUE(QTest::qWaitFor([&] { return !window_->faultBanner()->isVisible(); }, 3000)) << window_->faultBannerText().toStdString();
  find<QCheckBox>("simTrackerLineClosed")->setChecked(true);
  ASSERT_TRUE(QTest::qWaitFor([&] { return window_->faultBanner()->isVisible(); }, 2000));
  // The tracker's re-initialisation fails on the closed line, it stays down, the control thread
  // latches a fault, and the banner says how to recover.
  ASSERT_TRUE(QTest::qWaitFor(
      [&] {
        return window_->faultBannerText().contains(QStringLiteral("Reset tracker")) && snap().control.safety == app::SafetyState::Fault;
      },
      10000))
      << window_->faultBannerText().toStdString();
  EXPECT_TRUE(window_->statusBarText().contains(QStringLiteral("tracker: down")));
  // The last frame is history now (older than the 100 ms stale period): the panel stops calling
  // its sensors OK and the distance is unknown rather than a stale number.
  ASSERT_TRUE(QTest::qWaitFor(
      [&] { return window_->trackingPanel()->sensorStatusText(app::SensorRole::Tip) == QStringLiteral("no fresh frame"); }, 2000));
  EXPECT_FALSE(console_->liveDistance_mm().has_value());

  // Reconnect the line, reset the tracker, acknowledge: the banner goes away.
  find<QCheckBox>("simTrackerLineClosed")->setChecked(false);
  QTest::mouseClick(find<QPushButton>("trackingReset"), Qt::LeftButton);
  ASSERT_TRUE(QTest::qWaitFor([&] { return !snap().tracker.down && snap().tracker.device == devices::DeviceState::Active; }, 5000));
  ASSERT_TRUE(QTest::qWaitFor(
      [&] {
        if (snap().control.safety == app::SafetyState::Fault && !snap().tracker.down) console_->acknowledge();
        return snap().control.safety == app::SafetyState::Normal;
      },
      5000))
      << snap().control.safety_reason;
  ASSERT_TRUE(QTest::qWaitFor([&] { return !window_->faultBanner()->isVisible(); }, 2000)) << window_->faultBannerText().toStdString();
  EXPECT_EQ(window_->trackingPanel()->sensorStatusText(app::SensorRole::Tip), QStringLiteral("OK"));
}

TEST_F(ConsoleOnSimulatedLab, StopTrackingStopsTheFramesAndStartTrackingBringsThemBack) {
  connectAndWaitReady();
  auto* button = find<QPushButton>("trackingStartStop");
  ASSERT_TRUE(button->isEnabled());
  EXPECT_TRUE(button->text().contains(QStringLiteral("top tracking")));
  QTest::mouseClick(button, Qt::LeftButton);
  ASSERT_TRUE(QTest::qWaitFor([&] { return snap().tracker.stopped_by_operator; }, 2000));
  ASSERT_TRUE(QTest::qWaitFor([&] { return button->text().contains(QStringLiteral("tart tracking")); }, 2000));
  EXPECT_TRUE(find<QLabel>("trackingState")->text().contains(QStringLiteral("tracking stopped")));
  // No fresh frame: the panel stops calling the sensors OK and the distance is unknown.
  ASSERT_TRUE(QTest::qWaitFor(
      [&] { return window_->trackingPanel()->sensorStatusText(app::SensorRole::Tip) == QStringLiteral("no fresh frame"); }, 2000));
  EXPECT_FALSE(console_->liveDistance_mm().has_value());

  QTest::mouseClick(button, Qt::LeftButton);
  ASSERT_TRUE(QTest::qWaitFor(
      [&] { return !snap().tracker.stopped_by_operator && snap().tracker.device == devices::DeviceState::Active; }, 3000));
  ASSERT_TRUE(QTest::qWaitFor(
      [&] { return window_->trackingPanel()->sensorStatusText(app::SensorRole::Tip) == QStringLiteral("OK"); }, 3000));
  EXPECT_TRUE(button->text().contains(QStringLiteral("top tracking")));
}

TEST_F(ConsoleOnSimulatedLab, CalibrationWizardCompletesOnSimulatedDataAndSavesTheVectors) {
  connectAndWaitReady();
  const TempDir tmp;
  const fs::path cfg = tmp.path / "wizard.toml";
  fs::copy_file(sourceConfig("cathnav.toml"), cfg, fs::copy_options::overwrite_existing);

  CalibrationWizard* w = window_->openCalibrationWizard();
  // The simulated coils are noisy and the reference coil sways with the heart: a coarse
  // precision and a small sample limit keep the test short; both ends are legitimate results.
  w->setPrecision_mm(1.0);
  w->setMaxSamples(60);
  w->setConfigPath(QString::fromStdString(cfg.string()));
  w->next();
  ASSERT_EQ(w->currentId(), CalibrationWizard::OffsetsPage);
  EXPECT_FALSE(w->currentPage()->isComplete());
  QTest::mouseClick(w->findChild<QPushButton*>(QStringLiteral("calibStartOffsets")), Qt::LeftButton);
  ASSERT_TRUE(QTest::qWaitFor([&] { return w->currentPage()->isComplete(); }, 10000));
  const CriterionView base = w->session()->baseCriterion();
  EXPECT_GE(base.n, 3);
  EXPECT_TRUE(w->findChild<QLabel*>(QStringLiteral("calibLiveOffsets"))->text().contains(QStringLiteral("n = ")));
  w->next();
  ASSERT_EQ(w->currentId(), CalibrationWizard::TipVectorPage);
  QTest::mouseClick(w->findChild<QPushButton*>(QStringLiteral("calibStartTip")), Qt::LeftButton);
  ASSERT_TRUE(QTest::qWaitFor([&] { return w->currentPage()->isComplete(); }, 10000));
  EXPECT_LE(w->session()->v6Criterion().n, 60);
  w->next();
  ASSERT_EQ(w->currentId(), CalibrationWizard::ResultPage);
  ASSERT_TRUE(w->result());
  QTest::mouseClick(w->findChild<QPushButton*>(QStringLiteral("calibSave")), Qt::LeftButton);
  EXPECT_TRUE(w->lastMessage().startsWith(QStringLiteral("saved"))) << w->lastMessage().toStdString();
  const config::AppConfig saved = config::loadAppConfig(cfg.string());
  EXPECT_LT((saved.calibration.v1_mm - w->result()->v1_sensor).norm(), 1e-3);
  EXPECT_LT((saved.calibration.v6_mm - w->result()->v6_sensor).norm(), 1e-3);
}

TEST_F(ConsoleOnSimulatedLab, ViewsRepaintAtTheTrackerRateAndTheCountersAreShown) {
  connectAndWaitReady();
  window_->showAllPanels();
  // The views repaint on new frames and the console counts it. How fast is a benchmark figure
  // (the two-minute Xvfb run in performance.md, "GUI"), not something to assert in a unit test
  // that also runs under the sanitizers.
  ASSERT_TRUE(QTest::qWaitFor([&] { return console_->perf().render_rate_hz >= 1.0; }, 5000))
      << "render " << console_->perf().render_rate_hz << " Hz";
  EXPECT_TRUE(QTest::qWaitFor([&] { return window_->statusBarText().contains(QStringLiteral("render")); }, 1000));
  EXPECT_TRUE(window_->view3d()->catheter().has_value());
  // The catheter drawn from the measured coils is about as long as the model's bending section.
  EXPECT_NEAR(window_->view3d()->catheter()->arc_length_mm, console_->config().catheter.bending_length_mm, 10.0);
}

TEST_F(ConsoleOnSimulatedLab, AScenarioRunsItsSetPointsAndReturnsToTheStartPose) {
  // Each run is a session of its own: keep it out of the user's session directory.
  char dir_template[] = "/tmp/cathnav-scn-XXXXXX";
  const fs::path dir = ::mkdtemp(dir_template);
  ::setenv("CATHNAV_SESSION_DIR", dir.c_str(), 1);
  connectAndWaitReady();
  session::ScenarioSpec spec;
  spec.kind = session::ScenarioKind::Deflection;
  spec.repetitions = 1;
  spec.step = 10.0;               // knob degrees: 2 steps per sweep
  spec.knob_amplitude_deg = 20.0;
  ScenarioPanel* panel = window_->scenarioPanel();
  panel->setSpec(spec);
  const model::HandlePosition start = snap().robot.commanded;
  QTest::mouseClick(find<QPushButton>("scenarioRun"), Qt::LeftButton);
  ASSERT_TRUE(panel->running()) << panel->statusText().toStdString();
  EXPECT_EQ(panel->setPointCount(), 5);  // 2·2 samples of the plan, then the start pose
  double knob_max = start.knob_deg;
  ASSERT_TRUE(QTest::qWaitFor(
      [&] {
        knob_max = std::max(knob_max, snap().robot.commanded.knob_deg);
        return !panel->running();
      },
      30000))
      << panel->statusText().toStdString();
  EXPECT_TRUE(panel->statusText().startsWith(QStringLiteral("scenario complete"))) << panel->statusText().toStdString();
  EXPECT_NEAR(knob_max, start.knob_deg + 20.0, 0.1);
  const double step = console_->config().robot.axis(model::Axis::Knob).unitsPerStep();
  EXPECT_NEAR(snap().robot.commanded.knob_deg, start.knob_deg, 2 * step);
  EXPECT_NEAR(snap().robot.commanded.twist_deg, start.twist_deg, 1e-9);

  // The run's own session: the scenario's meta, one sample per plan point in order, each paired
  // with a control cycle that has the calibrated tip and the model's (what the analysis needs).
  ASSERT_FALSE(panel->recordingPath().empty());
  EXPECT_EQ(fs::path(panel->recordingPath()).parent_path(), dir);
  EXPECT_TRUE(panel->statusText().contains(QString::fromStdString(panel->recordingPath())));
  const session::SessionData data = session::loadSessionData(panel->recordingPath());
  EXPECT_EQ(data.meta.at("scenario.kind"), "deflection");
  EXPECT_EQ(data.meta.at("session.kind"), "scenario");
  EXPECT_FALSE(data.meta.at("config_text").empty());
  const session::ScenarioPlan plan = session::planScenario(panel->spec(), start, console_->config().robot);
  ASSERT_EQ(plan.points.size(), 4u);
  ASSERT_EQ(data.steps.size(), plan.points.size());
  for (std::size_t i = 0; i < data.steps.size(); ++i) {
    EXPECT_EQ(data.steps[i].repetition, plan.points[i].repetition);
    EXPECT_EQ(data.steps[i].step, plan.points[i].step);
    EXPECT_NEAR(data.steps[i].knob_deg, plan.points[i].pose.knob_deg, 1e-9);
    EXPECT_NEAR(data.steps[i].twist_deg, start.twist_deg, 1e-9);
  }
  std::size_t skipped = 0;
  const auto samples = session::pairScenarioSamples(data, &skipped);
  EXPECT_EQ(samples.size(), 4u);
  EXPECT_EQ(skipped, 0u);
  for (const auto& s : samples) {
    EXPECT_TRUE(s.cycle.tip_measured_o1_mm.allFinite());
    EXPECT_TRUE(s.cycle.tip_model_o1_mm.allFinite());
    EXPECT_LE(s.cycle.t_s, s.step.t_s);
  }
  ::unsetenv("CATHNAV_SESSION_DIR");
  fs::remove_all(dir);
}

TEST_F(ConsoleOnSimulatedLab, ClickingInThe3DViewSetsTheTarget) {
  View3D* v = window_->view3d();
  const QPoint centre(v->width() / 2, v->height() / 2);
  QTest::mouseClick(v, Qt::LeftButton, Qt::ShiftModifier, centre);
  EXPECT_EQ(console_->targetChoice(), TargetChoice::Clicked);
  EXPECT_LT((console_->manualTarget_mm() - v->camera().target()).norm(), 1.0);
  EXPECT_TRUE(find<QRadioButton>("targetClicked")->isChecked());
}

TEST_F(ConsoleOnSimulatedLab, TheWindowLayoutIsRemembered) {
  auto* plots = window_->findChild<QDockWidget*>(QStringLiteral("dockPlots"));
  ASSERT_NE(plots, nullptr);
  plots->hide();
  window_->saveLayout();
  window_.reset();
  window_ = std::make_unique<MainWindow>(*console_);
  window_->show();
  auto* again = window_->findChild<QDockWidget*>(QStringLiteral("dockPlots"));
  ASSERT_NE(again, nullptr);
  EXPECT_TRUE(again->isHidden());
}

/// The lab `cathnav` starts by default: the Aurora, VXM and encoder emulators on
/// pseudo-terminals, opened by the real drivers.
class ConsoleOnPtyLab : public ConsoleOnSimulatedLab {
 protected:
  std::unique_ptr<CathLab> makeLab() const override {
    return makeSimulatedCathLab(sourceConfig("cathnav.toml"), sourceConfig("plant/default.toml"));
  }
};

TEST_F(ConsoleOnPtyLab, ConnectTracksAndASetPointMovesTheRobotThroughTheRealDrivers) {
  connectAndWaitReady();
  EXPECT_EQ(window_->trackingPanel()->sensorStatusText(app::SensorRole::Base), QStringLiteral("OK"));
  EXPECT_TRUE(QTest::qWaitFor([&] { return window_->trackingPanel()->measuredFrameRate_hz() > 30.0; }, 3000))
      << window_->trackingPanel()->measuredFrameRate_hz() << " Hz";
  // A motorized set point from the robot panel goes out as a VXM program and the stage's
  // encoder follows it (the navigation itself over this lab is the app layer's end-to-end test).
  const double start = snap().robot.commanded.knob_deg;
  const double goal = start > 0.0 ? start - 10.0 : start + 10.0;
  find<QDoubleSpinBox>("robotSetPoint_knob")->setValue(goal);
  QTest::mouseClick(find<QPushButton>("robotGo_knob"), Qt::LeftButton);
  const double step = console_->config().robot.axis(model::Axis::Knob).unitsPerStep();
  ASSERT_TRUE(QTest::qWaitFor(
      [&] {
        return snap().robot.activity == app::RobotActivity::Idle && std::abs(snap().robot.commanded.knob_deg - goal) <= 2 * step &&
               snap().control.encoder.valid && std::abs(snap().control.encoder.position.knob_deg - goal) <= 0.5;
      },
      10000))
      << "registers " << snap().robot.commanded.knob_deg << "°, encoder " << snap().control.encoder.position.knob_deg << "°";
  // The panel shows it in degrees ("<value> °"), refreshed in the same tick as the snapshot.
  EXPECT_NEAR(window_->robotPanel()->axisReadout(model::Axis::Knob).section(QLatin1Char(' '), 0, 0).toDouble(), goal, 2 * step);
  EXPECT_EQ(console_->perf().control_frames_missed, 0u);
}

TEST_F(ConsoleOnPtyLab, ClosingTheEmulatedAurorasLineRaisesTheFaultBanner) {
  connectAndWaitReady();
  EXPECT_FALSE(window_->faultBanner()->isVisible());
  find<QCheckBox>("simTrackerLineClosed")->setChecked(true);
  ASSERT_TRUE(QTest::qWaitFor([&] { return window_->faultBanner()->isVisible(); }, 2000));
  // The driver's re-initialisation fails on the hung-up line, the tracker stays down, the
  // control thread latches a fault, and the banner says how to recover.
  ASSERT_TRUE(QTest::qWaitFor(
      [&] {
        return window_->faultBannerText().contains(QStringLiteral("Reset tracker")) && snap().control.safety == app::SafetyState::Fault;
      },
      15000))
      << window_->faultBannerText().toStdString();
  EXPECT_TRUE(window_->statusBarText().contains(QStringLiteral("tracker: down")));
  EXPECT_TRUE(QTest::qWaitFor(
      [&] { return window_->trackingPanel()->sensorStatusText(app::SensorRole::Tip) == QStringLiteral("no fresh frame"); }, 2000));
  // This emulator cannot plug the cable back in: the switch says so instead of pretending.
  EXPECT_FALSE(find<QCheckBox>("simTrackerLineClosed")->isEnabled());
}

}  // namespace
}  // namespace cathnav::ui
