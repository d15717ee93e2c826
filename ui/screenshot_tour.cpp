#include "cathnav/ui/screenshot_tour.hpp"

#include <QDir>
#include <QDockWidget>
#include <QPixmap>

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>

#include "cathnav/anatomy/mesh_io.hpp"
#include "cathnav/anatomy/triangle_mesh.hpp"
#include "cathnav/ui/anatomy_panel.hpp"

#include "cathnav/ui/calibration_wizard.hpp"
#include "cathnav/ui/console.hpp"
#include "cathnav/ui/main_window.hpp"

namespace cathnav::ui {

ScreenshotTour::ScreenshotTour(MainWindow& window, QString directory, QObject* parent)
    : QObject(parent), window_(window), dir_(std::move(directory)) {
  Console& c = window_.console();
  auto snap = [&c]() -> const app::AppSnapshot& { return c.latest(); };
  auto nav = [snap]() { return snap().control.nav; };
  auto wizard = [this]() { return window_.openCalibrationWizard(); };
  auto landmarks = [&c]() {
    std::vector<std::string> names;
    if (const auto ch = c.lab().chamber())
      for (const auto& l : ch->landmarks) names.push_back(l.name);
    return names;
  };

  steps_.push_back({QStringLiteral("01-start.png"), [] {}, [] { return true; }, 5.0, 1.0});
  steps_.push_back({QStringLiteral("02-connected.png"), [&c] { c.connectLab(); },
                    [&c, snap] {
                      return c.hasSnapshot() && snap().robot.homed && snap().robot.activity == app::RobotActivity::Idle &&
                             c.tip_mm().has_value() && snap().control.safety == app::SafetyState::Normal;
                    },
                    30.0, 3.0});
  steps_.push_back({QStringLiteral("03-calibration-offsets.png"),
                    [wizard] {
                      CalibrationWizard* w = wizard();
                      w->move(60, 60);
                      w->setPrecision_mm(0.2);
                      w->setMaxSamples(150);
                      w->next();
                      w->startStep();
                    },
                    [wizard] { return wizard()->currentPage()->isComplete(); }, 30.0, 0.5, true});
  steps_.push_back({QStringLiteral("04-calibration-tip.png"),
                    [wizard] {
                      wizard()->next();
                      wizard()->startStep();
                    },
                    [wizard] { return wizard()->currentPage()->isComplete(); }, 30.0, 0.5, true});
  steps_.push_back({QStringLiteral("05-calibration-result.png"), [wizard] { wizard()->next(); }, [] { return true; }, 5.0, 0.5,
                    true});
  steps_.push_back({QStringLiteral("06-navigating.png"),
                    [&c, wizard, landmarks] {
                      wizard()->close();
                      c.markUndoStart();
                      const auto names = landmarks();
                      if (names.size() > 1) c.lab().placeReferenceAt(names[1]);
                      c.setTargetChoice(TargetChoice::ReferenceSensor);
                      c.navigate(true);
                    },
                    [nav] { return nav().task == control::NavTask::Automatic && nav().moves_issued >= 3; }, 60.0, 0.0});
  steps_.push_back({QStringLiteral("07-arrived.png"), [] {},
                    [nav] { return nav().task == control::NavTask::Automatic && nav().state == control::NavState::Holding; },
                    120.0, 0.3});
  steps_.push_back({QString(),
                    [&c, landmarks] {
                      const auto names = landmarks();
                      if (names.size() > 2) c.lab().placeReferenceAt(names[2]);
                      c.navigate(true);
                    },
                    [snap] { return snap().robot.activity == app::RobotActivity::Moving; }, 60.0, 0.3});
  steps_.push_back({QStringLiteral("08-stopped.png"), [&c] { c.stop(QStringLiteral("operator (tour)")); },
                    [nav] { return nav().state == control::NavState::Stopped; }, 5.0, 1.0});
  steps_.push_back({QStringLiteral("09-undo.png"), [&c] { c.startUndo(); },
                    [nav] { return nav().task == control::NavTask::Undo && nav().state == control::NavState::Holding; }, 90.0,
                    1.5});
  // Anatomy (issue 8): the simulated chamber as a mesh in its own frame, registered by touching
  // the three landmarks with the tip and typing each one's mesh point, as the user guide says.
  auto meshPoint = [&c](std::size_t i) -> std::optional<Eigen::Vector3d> {
    const auto ch = c.lab().chamber();
    if (!ch || i >= ch->landmarks.size()) return std::nullopt;
    return ch->T_tracker_chamber.inverse() * ch->landmarks[i].wall_mm;
  };
  auto moves_at_goal = std::make_shared<std::uint64_t>(0);
  auto arrivedAnew = [nav, moves_at_goal] {
    return nav().task == control::NavTask::Automatic && nav().state == control::NavState::Holding &&
           nav().moves_issued > *moves_at_goal;
  };
  auto goTo = [&c, nav, landmarks, moves_at_goal](std::size_t i) {
    const auto names = landmarks();
    if (i >= names.size()) return;
    *moves_at_goal = nav().moves_issued;
    c.lab().placeReferenceAt(names[i]);
    c.setTargetChoice(TargetChoice::ReferenceSensor);
    c.navigate(true);
  };
  auto pairAt = [this, meshPoint](std::size_t i) {
    if (const auto p = meshPoint(i)) {
      window_.anatomyPanel()->setMeshPoint(*p);
      if (!window_.anatomyPanel()->addTipPair()) ok_ = false;
    }
  };
  steps_.push_back({QString(),
                    [this, &c, goTo] {
                      const auto ch = c.lab().chamber();
                      if (!ch) return;
                      anatomy::TriangleMesh mesh = anatomy::ellipsoidMesh(ch->semi_axes_mm, 48, 96);
                      mesh.name = "simulated-chamber";
                      // In the temporary directory, not beside the screenshots (docs/images/ui).
                      const QString path = QDir(QDir::tempPath()).filePath(QStringLiteral("cathnav-tour-simulated-chamber.ply"));
                      anatomy::saveMeshPly(mesh, path.toStdString());
                      if (!window_.anatomyPanel()->loadMeshFile(path)) ok_ = false;
                      goTo(0);
                    },
                    arrivedAnew, 90.0, 0.5});
  for (std::size_t i = 1; i < 3; ++i) {
    steps_.push_back({QString(),
                      [pairAt, goTo, i] {
                        pairAt(i - 1);
                        goTo(i);
                      },
                      arrivedAnew, 90.0, 0.5});
  }
  steps_.push_back({QStringLiteral("12-anatomy.png"),
                    [this, pairAt] {
                      pairAt(2);
                      if (!window_.anatomyPanel()->registerNow()) ok_ = false;
                      for (QWidget* w = window_.anatomyPanel(); w; w = w->parentWidget()) {
                        if (auto* dock = qobject_cast<QDockWidget*>(w)) {
                          dock->show();
                          dock->raise();
                          break;
                        }
                      }
                    },
                    [&c] { return c.anatomyRegistration().has_value(); }, 10.0, 1.5});
  steps_.push_back({QStringLiteral("10-fault.png"), [&c] { c.lab().setTrackerLineClosed(true); },
                    [this] { return window_.faultBannerText().contains(QStringLiteral("Reset tracker")); }, 10.0, 0.5});
  connect(&timer_, &QTimer::timeout, this, &ScreenshotTour::tick);
}

void ScreenshotTour::start() {
  QDir().mkpath(dir_);
  index_ = 0;
  acted_ = false;
  timer_.start(100);
}

void ScreenshotTour::shoot(const Step& s) {
  if (s.name.isEmpty()) return;
  QWidget* w = &window_;
  if (s.grab_dialog) w = window_.openCalibrationWizard();
  const QString path = QDir(dir_).filePath(s.name);
  const bool saved = w->grab().save(path, "PNG");
  std::fprintf(stderr, "cathnav tour: %s %s\n", qPrintable(path), saved ? "written" : "FAILED");
  ok_ = ok_ && saved;
}

void ScreenshotTour::tick() {
  if (index_ >= steps_.size()) {
    timer_.stop();
    emit finished(ok_);
    return;
  }
  Step& s = steps_[index_];
  if (!acted_) {
    acted_ = true;
    ready_seen_ = false;
    step_timer_.start();
    s.act();
    return;
  }
  const bool timed_out = step_timer_.elapsed() > static_cast<qint64>(s.timeout_s * 1000);
  if (!ready_seen_ && (s.ready() || timed_out)) {
    ready_seen_ = true;
    ready_timer_.start();
    if (timed_out) {
      std::fprintf(stderr, "cathnav tour: step %zu (%s) timed out; taking the picture anyway\n", index_, qPrintable(s.name));
      ok_ = false;
    }
  }
  if (ready_seen_ && ready_timer_.elapsed() >= static_cast<qint64>(s.extra_delay_s * 1000)) {
    shoot(s);
    ++index_;
    acted_ = false;
  }
}

}  // namespace cathnav::ui
