// The console's OpenIGTLink row (issue 8): "targets from network" is the operator's switch of the
// lab's server, off until ticked, unavailable where no server runs, logged when changed, and
// turned off when a recording is opened for playback (nothing may move the robot then).
#include <QCheckBox>
#include <QLabel>
#include <QSettings>
#include <QTest>

#include <filesystem>
#include <memory>
#include <string>
#include <unistd.h>
#include <gtest/gtest.h>

#include "cathnav/igtl/igtl_server.hpp"
#include "cathnav/ui/cath_lab.hpp"
#include "cathnav/ui/console.hpp"
#include "cathnav/ui/main_window.hpp"
#include "cathnav/ui/navigation_panel.hpp"
#include "ui_test_support.hpp"

namespace cathnav::ui {
namespace {

namespace fs = std::filesystem;
using testing::sourceConfig;
using testing::fileText;
using testing::TempDir;


class ConsoleNetwork : public ::testing::Test {
 protected:
  void open(const LabOptions& o) {
    QSettings().clear();
    ASSERT_NO_THROW(lab_ = makeDirectSimulatedCathLab(sourceConfig("cathnav.toml"), sourceConfig("plant/default.toml"), o));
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
  QCheckBox* box() const { return window_->navigationPanel()->findChild<QCheckBox*>(QStringLiteral("networkTargets")); }
  QString label() const { return window_->navigationPanel()->findChild<QLabel*>(QStringLiteral("networkLabel"))->text(); }
  bool logHas(const std::string& text) const {
    for (const auto& e : lab_->stack().log().since(0))
      if (e.message == text) return true;
    return false;
  }

  std::unique_ptr<CathLab> lab_;
  std::unique_ptr<Console> console_;
  std::unique_ptr<MainWindow> window_;
};

TEST_F(ConsoleNetwork, WithoutAServerTheSwitchIsUnavailableAndSaysHowToStartOne) {
  open(LabOptions{});
  ASSERT_EQ(lab_->networkServer(), nullptr);  // [igtl] enabled = false in the shipped file
  console_->tick();
  ASSERT_NE(box(), nullptr);
  EXPECT_FALSE(box()->isEnabled());
  EXPECT_FALSE(box()->isChecked());
  EXPECT_TRUE(label().contains(QStringLiteral("--igtl"))) << label().toStdString();
}

TEST_F(ConsoleNetwork, TheSwitchIsOffUntilTickedAndTurnsTheServersAcceptanceOnAndOffWithALogLine) {
  LabOptions o;
  o.igtl = true;
  o.igtl_port = 0;  // any free port
  open(o);
  igtl::IgtlServer* server = lab_->networkServer();
  ASSERT_NE(server, nullptr);
  console_->connectLab();
  ASSERT_TRUE(QTest::qWaitFor([&] { return server->running(); }, 5000)) << lab_->networkServerError();
  ASSERT_TRUE(QTest::qWaitFor([&] { return box()->isEnabled(); }, 5000));
  EXPECT_FALSE(box()->isChecked());
  EXPECT_FALSE(server->acceptTargets());
  EXPECT_TRUE(label().contains(QStringLiteral("port %1").arg(server->port()))) << label().toStdString();

  QTest::mouseClick(box(), Qt::LeftButton);
  EXPECT_TRUE(server->acceptTargets());
  EXPECT_TRUE(logHas("operator enabled targets from network"));
  console_->tick();
  EXPECT_TRUE(box()->isChecked());

  QTest::mouseClick(box(), Qt::LeftButton);
  EXPECT_FALSE(server->acceptTargets());
  EXPECT_TRUE(logHas("operator disabled targets from network"));
}

TEST_F(ConsoleNetwork, OpeningARecordingForPlaybackTurnsNetworkTargetsOff) {
  // A short session to play back, recorded by a console of its own.
  const std::string file = (fs::temp_directory_path() / ("cathnav-net-" + std::to_string(::getpid()) + ".session")).string();
  fs::remove(file);
  {
    auto rec_lab = makeDirectSimulatedCathLab(sourceConfig("cathnav.toml"), sourceConfig("plant/default.toml"), LabOptions{file, false, {}});
    rec_lab->start();
    ASSERT_TRUE(QTest::qWaitFor([&] { return rec_lab->stack().snapshot(10).control.frames_processed > 20; }, 10000));
    rec_lab->shutdown();
  }
  LabOptions o;
  o.igtl = true;
  o.igtl_port = 0;
  open(o);
  igtl::IgtlServer* server = lab_->networkServer();
  ASSERT_NE(server, nullptr);
  console_->connectLab();
  ASSERT_TRUE(QTest::qWaitFor([&] { return box()->isEnabled(); }, 5000));
  QTest::mouseClick(box(), Qt::LeftButton);
  ASSERT_TRUE(server->acceptTargets());

  ASSERT_TRUE(window_->openPlaybackFile(QString::fromStdString(file))) << window_->statusMessageText().toStdString();
  EXPECT_FALSE(server->acceptTargets());
  EXPECT_TRUE(logHas("targets from network disabled for playback"));
  console_->tick();
  EXPECT_FALSE(box()->isChecked());
  EXPECT_FALSE(box()->isEnabled());
  console_->closePlayback();
  console_->tick();
  // Back live: available again, and still off until the operator ticks it.
  EXPECT_TRUE(box()->isEnabled());
  EXPECT_FALSE(box()->isChecked());
  EXPECT_FALSE(server->acceptTargets());
  fs::remove(file);
}

}  // namespace
}  // namespace cathnav::ui
