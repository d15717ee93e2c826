// The console records its session (issue 7): every lab the console drives writes a session file
// the engineer can replay, with what `cathnav-cli navigate --record` writes (frames, the
// navigator's per-frame control_cycles rows, commands, operator actions, the configuration and
// calibration in force), and never overwrites one.
#include <QPushButton>
#include <QSettings>
#include <QTest>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <gtest/gtest.h>

#include "cathnav/session/reader.hpp"
#include "cathnav/ui/cath_lab.hpp"
#include "cathnav/ui/console.hpp"
#include "cathnav/ui/main_window.hpp"
#include "ui_test_support.hpp"

namespace cathnav::ui {
namespace {

namespace fs = std::filesystem;
using testing::sourceConfig;
using testing::fileText;
using testing::TempDir;




TEST(ConsoleRecording, AConsoleSessionIsRecordedWithFramesControlCyclesActionsAndTheConfigInForce) {
  QSettings().clear();
  TempDir dir;
  const std::string file = (dir.path / "console.session").string();
  std::unique_ptr<CathLab> lab;
  ASSERT_NO_THROW(lab = makeDirectSimulatedCathLab(sourceConfig("cathnav.toml"), sourceConfig("plant/default.toml"), LabOptions{file, false, {}}));
  EXPECT_EQ(lab->recordingPath(), file);
  std::uint64_t frames_seen = 0;
  {
    Console console(*lab);
    MainWindow window(console);
    window.show();
    EXPECT_TRUE(window.windowTitle().contains(QStringLiteral("recording to"))) << window.windowTitle().toStdString();
    EXPECT_TRUE(window.windowTitle().contains(QString::fromStdString(file)));
    console.startTimer();
    console.connectLab();
    ASSERT_TRUE(QTest::qWaitFor([&] { return console.latest().control.frames_processed > 60; }, 20000));
    auto* stop = window.findChild<QPushButton*>(QStringLiteral("stopButton"));
    ASSERT_NE(stop, nullptr);
    QTest::mouseClick(stop, Qt::LeftButton);
    ASSERT_TRUE(QTest::qWaitFor([&] { return console.latest().control.safety == app::SafetyState::Stopped; }, 5000));
    frames_seen = console.latest().control.frames_processed;
    console.stopTimer();
    lab->shutdown();
  }
  lab.reset();  // closes the recorder

  session::SessionReader reader(file);
  const session::SessionSummary sum = reader.summary();
  EXPECT_TRUE(sum.clean_close);
  EXPECT_GE(sum.frame_rows, frames_seen);
  EXPECT_EQ(sum.unaccounted_frames, 0u);
  EXPECT_EQ(reader.metaValue("session.kind"), "console");
  EXPECT_EQ(reader.metaValue("config_text"), fileText(sourceConfig("cathnav.toml")));
  EXPECT_FALSE(reader.metaValue("calibration_text").empty());
  // The navigator's per-frame rows, with the calibrated key positions (Alg 3.3) filled in.
  const auto cycles = reader.controlCycles();
  ASSERT_GE(cycles.size(), frames_seen);
  std::size_t calibrated = 0;
  for (const auto& c : cycles) calibrated += c.o6_mm.allFinite() ? 1 : 0;
  EXPECT_GT(calibrated, cycles.size() / 2);
  bool stop_recorded = false;
  for (const auto& a : reader.userActions()) stop_recorded = stop_recorded || a.action == "estop";
  EXPECT_TRUE(stop_recorded);
}

TEST(ConsoleRecording, AnExistingSessionFileIsNeverOverwritten) {
  TempDir dir;
  const std::string file = (dir.path / "taken.session").string();
  { std::ofstream(file) << "an earlier session"; }
  EXPECT_ANY_THROW(makeDirectSimulatedCathLab(sourceConfig("cathnav.toml"), sourceConfig("plant/default.toml"), LabOptions{file, false, {}}));
  EXPECT_EQ(fileText(file), "an earlier session");
}

TEST(ConsoleRecording, WithoutARecordPathTheLabDoesNotRecordAndTheTitleSaysSo) {
  QSettings().clear();
  auto lab = makeDirectSimulatedCathLab(sourceConfig("cathnav.toml"), sourceConfig("plant/default.toml"));
  EXPECT_TRUE(lab->recordingPath().empty());
  Console console(*lab);
  MainWindow window(console);
  EXPECT_TRUE(window.windowTitle().contains(QStringLiteral("not recording")));
}

TEST(ConsoleRecording, TheDefaultSessionPathIsANewFileInTheSessionDirectory) {
  TempDir dir;
  const fs::path sessions = dir.path / "a" / "b";
  ::setenv("CATHNAV_SESSION_DIR", sessions.c_str(), 1);
  const std::string first = defaultSessionPath();
  EXPECT_TRUE(fs::is_directory(sessions));
  EXPECT_EQ(fs::path(first).parent_path(), sessions);
  EXPECT_EQ(fs::path(first).filename().string().rfind("cathnav-", 0), 0u);
  EXPECT_EQ(fs::path(first).extension(), ".session");
  EXPECT_FALSE(fs::exists(first));
  // A session started in the same second as an existing file gets another name.
  { std::ofstream(first) << "x"; }
  const std::string second = defaultSessionPath();
  EXPECT_NE(second, first);
  EXPECT_FALSE(fs::exists(second));
  ::unsetenv("CATHNAV_SESSION_DIR");
}

}  // namespace
}  // namespace cathnav::ui
