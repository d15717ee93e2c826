// The console's anatomy mesh (issue 8): a chamber surface is loaded in its own frame, registered
// to the tracker frame from paired landmarks, shown in the 3D view, picked on, and the
// registration goes into the session. The mesh is a box written to a temporary STL; the
// landmarks are its corners and the same corners moved by a known rigid transform, so the
// registration must give back exactly that transform.
#include <QDoubleSpinBox>
#include <QLabel>
#include <QPushButton>
#include <QSettings>
#include <QSignalSpy>
#include <QTableWidget>
#include <QTest>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <vector>
#include <gtest/gtest.h>

#include "cathnav/anatomy/mesh_io.hpp"
#include "cathnav/anatomy/registration.hpp"
#include "cathnav/anatomy/triangle_mesh.hpp"
#include "cathnav/session/reader.hpp"
#include "cathnav/ui/anatomy_panel.hpp"
#include "cathnav/ui/cath_lab.hpp"
#include "cathnav/ui/console.hpp"
#include "cathnav/ui/main_window.hpp"
#include "cathnav/ui/view3d.hpp"
#include "ui_test_support.hpp"

namespace cathnav::ui {
namespace {

namespace fs = std::filesystem;

using testing::sourceConfig;
using testing::TempDir;

/// A 40 × 30 × 20 mm box with its corner at `origin`, every face counter-clockwise seen from
/// outside (vertex i has the bits x, y, z of i).
anatomy::TriangleMesh box(const Eigen::Vector3d& origin) {
  anatomy::TriangleMesh m;
  m.name = "box";
  for (int i = 0; i < 8; ++i) {
    m.vertices.push_back(origin + Eigen::Vector3d((i & 1) ? 40.0 : 0.0, (i & 2) ? 30.0 : 0.0, (i & 4) ? 20.0 : 0.0));
  }
  m.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 5}, {0, 5, 4},
             {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return m;
}

/// The transform the tests register with: a rotation about a skew axis and a translation to
/// where a chamber sits in the Aurora's field.
Eigen::Isometry3d knownTransform() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, 3.0).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(-20.0, 35.0, -180.0);
  return T;
}

class ConsoleAnatomyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    QSettings().clear();
    lab_ = makeDirectSimulatedCathLab(sourceConfig("cathnav.toml"), sourceConfig("plant/default.toml"));
    console_ = std::make_unique<Console>(*lab_);
    mesh_path_ = (dir_.path / "box.stl").string();
    anatomy::saveMeshAsciiStl(box({10.0, -5.0, 3.0}), mesh_path_);
  }
  void TearDown() override {
    console_.reset();
    lab_->shutdown();
  }

  /// Loads the box and pairs each of its (loaded) vertices with T · vertex.
  void loadAndPair(const Eigen::Isometry3d& T) {
    QString error;
    ASSERT_TRUE(console_->loadAnatomyMesh(QString::fromStdString(mesh_path_), &error)) << error.toStdString();
    for (const auto& v : console_->anatomyMesh()->vertices) ASSERT_TRUE(console_->addRegistrationPair(v, T * v));
  }

  TempDir dir_;
  std::string mesh_path_;
  std::unique_ptr<CathLab> lab_;
  std::unique_ptr<Console> console_;
};

TEST_F(ConsoleAnatomyTest, LoadsAMeshInItsOwnFrameAndRegistersItWithTheKnownTransform) {
  QSignalSpy changed(console_.get(), &Console::anatomyChanged);
  const Eigen::Isometry3d T = knownTransform();
  loadAndPair(T);
  ASSERT_TRUE(console_->hasAnatomyMesh());
  const anatomy::TriangleMesh& mesh = *console_->anatomyMesh();
  EXPECT_EQ(mesh.vertices.size(), 8u);  // the STL's facet corners joined again
  EXPECT_EQ(mesh.faces.size(), 12u);
  EXPECT_TRUE(console_->anatomyMeshIndex()->closed());
  EXPECT_NEAR(anatomy::enclosedVolume(mesh), 40.0 * 30.0 * 20.0, 1e-3);
  EXPECT_EQ(console_->registeredMesh(), nullptr);  // not in the tracker frame before registration
  EXPECT_FALSE(console_->anatomyFre_mm());

  QString error;
  const auto reg = console_->registerAnatomy(&error);
  ASSERT_TRUE(reg) << error.toStdString();
  EXPECT_LE(reg->fre_rms_mm, 0.1);
  ASSERT_TRUE(console_->anatomyFre_mm());
  EXPECT_DOUBLE_EQ(*console_->anatomyFre_mm(), reg->fre_rms_mm);
  EXPECT_TRUE(console_->registrationFitsPairs());
  EXPECT_EQ(reg->residuals_mm.size(), 8u);
  EXPECT_LT((reg->T_fixed_moving.linear() - T.linear()).norm(), 1e-9);
  EXPECT_LT((reg->T_fixed_moving.translation() - T.translation()).norm(), 1e-9);

  // The registered mesh is the loaded one moved by T, vertex for vertex, in the tracker frame.
  const anatomy::TriangleMesh* tracker_mesh = console_->registeredMesh();
  ASSERT_NE(tracker_mesh, nullptr);
  ASSERT_EQ(tracker_mesh->vertices.size(), mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    EXPECT_LT((tracker_mesh->vertices[i] - T * mesh.vertices[i]).norm(), 1e-6) << "vertex " << i;
  }
  EXPECT_EQ(tracker_mesh->faces, mesh.faces);
  // The index answers in the tracker frame: T of the box's centre is inside, 10 mm below the
  // bottom face (z = 3 in the mesh frame) is 10 mm away.
  const Eigen::Vector3d centre_mesh(30.0, 10.0, 13.0);
  EXPECT_TRUE(console_->registeredMeshIndex()->contains(T * centre_mesh));
  EXPECT_NEAR(console_->registeredMeshIndex()->closestPoint(T * Eigen::Vector3d(30.0, 10.0, -7.0)).distance, 10.0, 1e-6);
  // load + 8 pairs + registration
  EXPECT_EQ(changed.count(), 10);

  // A pair added after the fit: the registration stays, but no longer matches the pairs.
  ASSERT_TRUE(console_->addRegistrationPair(mesh.vertices[0], T * mesh.vertices[0]));
  EXPECT_FALSE(console_->registrationFitsPairs());
  EXPECT_TRUE(console_->anatomyRegistration());
}

TEST_F(ConsoleAnatomyTest, ARegistrationWithNoiseReportsTheResidualsItLeaves) {
  // Two corners displaced along ±z in the tracker frame by 1 mm: the fit cannot absorb
  // them all, so the FRE is above zero and each residual is what |T̂·m − f| gives.
  const Eigen::Isometry3d T = knownTransform();
  loadAndPair(T);
  const auto& mesh = *console_->anatomyMesh();
  console_->clearRegistrationPairs();
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    Eigen::Vector3d f = T * mesh.vertices[i];
    if (i == 0) f.z() += 1.0;
    if (i == 7) f.z() -= 1.0;
    ASSERT_TRUE(console_->addRegistrationPair(mesh.vertices[i], f));
  }
  const auto reg = console_->registerAnatomy();
  ASSERT_TRUE(reg);
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const auto& pair = console_->registrationPairs()[i];
    const double r = (reg->T_fixed_moving * pair.mesh_mm - pair.tracker_mm).norm();
    EXPECT_NEAR(reg->residuals_mm[i], r, 1e-9);
    sum_sq += r * r;
  }
  EXPECT_NEAR(reg->fre_rms_mm, std::sqrt(sum_sq / 8.0), 1e-9);
  EXPECT_GT(reg->fre_rms_mm, 0.05);
  EXPECT_LT(reg->fre_rms_mm, 1.0);
}

TEST_F(ConsoleAnatomyTest, FewerThanThreePairsIsAClearErrorAndNoRegistration) {
  const Eigen::Isometry3d T = knownTransform();
  ASSERT_TRUE(console_->loadAnatomyMesh(QString::fromStdString(mesh_path_)));
  const auto& v = console_->anatomyMesh()->vertices;
  ASSERT_TRUE(console_->addRegistrationPair(v[0], T * v[0]));
  ASSERT_TRUE(console_->addRegistrationPair(v[1], T * v[1]));
  QString error;
  EXPECT_FALSE(console_->registerAnatomy(&error));
  EXPECT_TRUE(error.contains(QStringLiteral("at least 3"))) << error.toStdString();
  EXPECT_TRUE(error.contains(QStringLiteral("2 landmark pair"))) << error.toStdString();
  EXPECT_FALSE(console_->anatomyRegistration());
  EXPECT_EQ(console_->registeredMesh(), nullptr);
}

TEST_F(ConsoleAnatomyTest, CollinearPairsAreAClearError) {
  ASSERT_TRUE(console_->loadAnatomyMesh(QString::fromStdString(mesh_path_)));
  const Eigen::Isometry3d T = knownTransform();
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d m(10.0 + 10.0 * i, -5.0, 3.0);  // along the box's bottom front edge
    ASSERT_TRUE(console_->addRegistrationPair(m, T * m));
  }
  QString error;
  EXPECT_FALSE(console_->registerAnatomy(&error));
  EXPECT_TRUE(error.contains(QStringLiteral("collinear"))) << error.toStdString();
  EXPECT_FALSE(console_->anatomyRegistration());
}

TEST_F(ConsoleAnatomyTest, NonFinitePairsAndRegistrationWithoutAMeshAreRefused) {
  QString error;
  EXPECT_FALSE(console_->addRegistrationPair(Eigen::Vector3d(std::nan(""), 0.0, 0.0), Eigen::Vector3d::Zero(), &error));
  EXPECT_TRUE(error.contains(QStringLiteral("finite"))) << error.toStdString();
  EXPECT_TRUE(console_->registrationPairs().empty());
  EXPECT_FALSE(console_->registerAnatomy(&error));
  EXPECT_TRUE(error.contains(QStringLiteral("no anatomy mesh"))) << error.toStdString();
  // No device runs: there is no tip to pair with, and the reason says so.
  EXPECT_FALSE(console_->currentTipForRegistration());
  EXPECT_FALSE(console_->addRegistrationPairAtTip(Eigen::Vector3d::Zero(), &error));
  EXPECT_TRUE(error.contains(QStringLiteral("no tracked tip"))) << error.toStdString();
}

TEST_F(ConsoleAnatomyTest, ABadFileIsAClearErrorAndLeavesTheConsoleAsItWas) {
  const Eigen::Isometry3d T = knownTransform();
  loadAndPair(T);
  ASSERT_TRUE(console_->registerAnatomy());
  const anatomy::MeshIndex* index_before = console_->anatomyMeshIndex();
  const anatomy::MeshIndex* registered_before = console_->registeredMeshIndex();
  const std::size_t pairs_before = console_->registrationPairs().size();

  const std::string missing = (dir_.path / "missing.stl").string();
  const std::string garbage = (dir_.path / "garbage.ply").string();
  { std::ofstream(garbage) << "this is not a PLY file\n"; }
  const std::string unsupported = (dir_.path / "chamber.vtk").string();
  { std::ofstream(unsupported) << "# vtk DataFile Version 3.0\n"; }
  for (const std::string& bad : {missing, garbage, unsupported}) {
    QSignalSpy changed(console_.get(), &Console::anatomyChanged);
    QString error;
    EXPECT_FALSE(console_->loadAnatomyMesh(QString::fromStdString(bad), &error)) << bad;
    EXPECT_TRUE(error.contains(QString::fromStdString(bad))) << error.toStdString();
    EXPECT_TRUE(error.startsWith(QStringLiteral("cannot load the anatomy mesh"))) << error.toStdString();
    EXPECT_EQ(changed.count(), 0);
    EXPECT_EQ(console_->anatomyMeshIndex(), index_before);
    EXPECT_EQ(console_->registeredMeshIndex(), registered_before);
    EXPECT_EQ(console_->registrationPairs().size(), pairs_before);
    EXPECT_EQ(console_->anatomyMeshPath().toStdString(), mesh_path_);
    EXPECT_TRUE(console_->anatomyRegistration());
  }
}

TEST_F(ConsoleAnatomyTest, LoadingAnotherMeshDropsThePairsAndTheRegistrationOfThePrevious) {
  loadAndPair(knownTransform());
  ASSERT_TRUE(console_->registerAnatomy());
  const std::string other = (dir_.path / "other.ply").string();
  anatomy::saveMeshPly(box({0.0, 0.0, 0.0}), other);
  ASSERT_TRUE(console_->loadAnatomyMesh(QString::fromStdString(other)));
  EXPECT_TRUE(console_->registrationPairs().empty());
  EXPECT_FALSE(console_->anatomyRegistration());
  EXPECT_EQ(console_->registeredMesh(), nullptr);
  EXPECT_EQ(console_->anatomyMeshPath().toStdString(), other);
}

TEST_F(ConsoleAnatomyTest, PickingInThe3DViewHitsTheRegisteredMeshSurface) {
  View3D view(*console_);
  view.resize(640, 520);
  view.show();
  view.camera().setViewport(640, 520);
  // Without a mesh a pick is on the plane through the view centre, as before.
  EXPECT_FALSE(view.pickOnAnatomy(320, 260));
  const Eigen::Vector3d plane_pick = view.pickPoint(320, 260);
  EXPECT_LT((plane_pick - view.camera().unproject(320, 260, view.camera().target())).norm(), 1e-9);

  const Eigen::Isometry3d T = knownTransform();
  loadAndPair(T);
  ASSERT_TRUE(console_->registerAnatomy());
  // The view framed the registered mesh when it appeared (anatomyChanged).
  const anatomy::MeshIndex& index = *console_->registeredMeshIndex();
  const Eigen::Vector3d centre_tracker = T * Eigen::Vector3d(30.0, 10.0, 13.0);
  EXPECT_LT((view.camera().target() - centre_tracker).norm(), 1e-6);

  const auto hit = view.pickOnAnatomy(320, 260);
  ASSERT_TRUE(hit);
  EXPECT_LE(index.closestPoint(*hit).distance, 1e-6);
  // The nearest hit: on the camera's side of the box centre.
  EXPECT_LT((*hit - view.camera().eye()).norm(), (centre_tracker - view.camera().eye()).norm());
  EXPECT_LT((view.pickPoint(320, 260) - *hit).norm(), 1e-12);
  // A pixel in the corner of the view sees past the box.
  EXPECT_FALSE(view.pickOnAnatomy(2, 2));

  // A known surface point: the centroid of the face that looks most squarely at the camera.
  // On a convex body a ray from outside through a front-facing point meets the surface there
  // first, so the pick at its pixel lands on it, to within the pixel's size.
  const anatomy::TriangleMesh& mesh = index.mesh();
  std::size_t best = 0;
  double best_facing = -2.0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3d c = (mesh.vertices[mesh.faces[f][0]] + mesh.vertices[mesh.faces[f][1]] + mesh.vertices[mesh.faces[f][2]]) / 3.0;
    const double facing = anatomy::faceNormal(mesh, f).dot((view.camera().eye() - c).normalized());
    if (facing > best_facing) {
      best_facing = facing;
      best = f;
    }
  }
  ASSERT_GT(best_facing, 0.3);
  const Eigen::Vector3d q = (mesh.vertices[mesh.faces[best][0]] + mesh.vertices[mesh.faces[best][1]] + mesh.vertices[mesh.faces[best][2]]) / 3.0;
  const auto px = view.camera().project(q);
  ASSERT_TRUE(px);
  const auto at_q = view.pickOnAnatomy(static_cast<int>(std::lround(px->x_px)), static_cast<int>(std::lround(px->y_px)));
  ASSERT_TRUE(at_q);
  EXPECT_LE(index.closestPoint(*at_q).distance, 1e-6);
  // Half a pixel's diagonal at the face's depth, divided by how squarely the face is seen.
  const double pixel_mm = view.camera().mmPerPixelAtTarget() * px->depth_mm / view.camera().distance();
  EXPECT_LT((*at_q - q).norm(), pixel_mm / best_facing) << "pick " << at_q->transpose() << " vs " << q.transpose();

  // Shift+click sends the hit as the target and as an anatomy point.
  std::vector<Eigen::Vector3d> targets, anatomy_points;
  QObject::connect(&view, &View3D::targetPicked, [&](const Eigen::Vector3d& p) { targets.push_back(p); });
  QObject::connect(&view, &View3D::anatomyPicked, [&](const Eigen::Vector3d& p) { anatomy_points.push_back(p); });
  QTest::mouseClick(&view, Qt::LeftButton, Qt::ShiftModifier, QPoint(320, 260));
  ASSERT_EQ(targets.size(), 1u);
  ASSERT_EQ(anatomy_points.size(), 1u);
  EXPECT_LT((targets[0] - *hit).norm(), 1e-9);
  EXPECT_LT((anatomy_points[0] - *hit).norm(), 1e-9);

  // Painting draws every face of the small mesh.
  (void)view.grab();
  EXPECT_EQ(view.anatomyFacesDrawn(), 12u);
}

TEST_F(ConsoleAnatomyTest, ABigMeshIsPaintedWithAStrideOverItsFacesButPickedOnAllOfThem) {
  // A flat 150 × 100 grid of 1 mm squares: 30 000 faces, above the paint limit.
  anatomy::TriangleMesh grid;
  grid.name = "grid";
  const int nx = 150, ny = 100;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) grid.vertices.emplace_back(i, j, 0.0);
  auto at = [&](int i, int j) { return static_cast<std::uint32_t>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      grid.faces.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      grid.faces.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  const std::string path = (dir_.path / "grid.ply").string();
  anatomy::saveMeshPly(grid, path);
  ASSERT_TRUE(console_->loadAnatomyMesh(QString::fromStdString(path)));
  ASSERT_EQ(console_->anatomyMesh()->faces.size(), 30000u);
  const Eigen::Isometry3d T = knownTransform();
  for (const Eigen::Vector3d& m : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(150, 0, 0), Eigen::Vector3d(0, 100, 0),
                                  Eigen::Vector3d(150, 100, 0)})
    ASSERT_TRUE(console_->addRegistrationPair(m, T * m));
  ASSERT_TRUE(console_->registerAnatomy());

  View3D view(*console_);
  view.resize(640, 520);
  view.show();
  // Seen face-on from the grid's normal side, so that every face projects.
  view.camera().lookFrom(T.linear() * Eigen::Vector3d::UnitZ(), T.linear() * Eigen::Vector3d::UnitY());
  (void)view.grab();
  // Every second face (stride ⌈30 000 / 20 000⌉ = 2).
  EXPECT_EQ(view.anatomyFacesDrawn(), 15000u);
  EXPECT_LE(view.anatomyFacesDrawn(), View3D::kMaxAnatomyFacesDrawn);
  // The pick uses the full index: the centre of the view is the grid's centre, on the plane.
  const auto hit = view.pickOnAnatomy(view.width() / 2, view.height() / 2);
  ASSERT_TRUE(hit);
  const Eigen::Vector3d in_mesh = T.inverse() * *hit;
  EXPECT_NEAR(in_mesh.z(), 0.0, 1e-6);
  EXPECT_NEAR(in_mesh.x(), 75.0, 1.0);
  EXPECT_NEAR(in_mesh.y(), 50.0, 1.0);
}

TEST(ConsoleAnatomy, TheRegistrationIsRecordedInTheSessionAndReadsBackToTheSameTransform) {
  QSettings().clear();
  TempDir dir;
  const std::string file = (dir.path / "anatomy.session").string();
  const std::string mesh_path = (dir.path / "chamber.stl").string();
  anatomy::saveMeshAsciiStl(box({10.0, -5.0, 3.0}), mesh_path);
  const Eigen::Isometry3d T = knownTransform();
  std::optional<anatomy::RigidRegistration> reg;
  std::unique_ptr<CathLab> lab;
  ASSERT_NO_THROW(lab = makeDirectSimulatedCathLab(sourceConfig("cathnav.toml"), sourceConfig("plant/default.toml"), LabOptions{file, false, {}}));
  {
    Console console(*lab);
    ASSERT_TRUE(console.loadAnatomyMesh(QString::fromStdString(mesh_path)));
    for (const auto& v : console.anatomyMesh()->vertices) ASSERT_TRUE(console.addRegistrationPair(v, T * v));
    reg = console.registerAnatomy();
    ASSERT_TRUE(reg);
    lab->shutdown();
  }
  lab.reset();  // closes the recorder

  session::SessionReader reader(file);
  EXPECT_EQ(reader.metaValue("anatomy.mesh_file"), mesh_path);
  const std::string text = reader.metaValue("anatomy.registration_text");
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text, anatomy::registrationText(*reg));
  const anatomy::RigidRegistration back = anatomy::parseRegistrationText(text);
  EXPECT_LT((back.T_fixed_moving.linear() - T.linear()).norm(), 1e-9);
  EXPECT_LT((back.T_fixed_moving.translation() - T.translation()).norm(), 1e-9);
  EXPECT_EQ(back.residuals_mm.size(), 8u);
  EXPECT_NEAR(std::stod(reader.metaValue("anatomy.fre_mm")), reg->fre_rms_mm, 1e-15);
}

TEST(ConsoleAnatomy, LoadingAnotherMeshAfterARegistrationEmptiesTheSessionsRegistration) {
  QSettings().clear();
  TempDir dir;
  const std::string file = (dir.path / "reload.session").string();
  const std::string first = (dir.path / "first.stl").string();
  const std::string second = (dir.path / "second.stl").string();
  anatomy::saveMeshAsciiStl(box({10.0, -5.0, 3.0}), first);
  anatomy::saveMeshAsciiStl(box({0.0, 0.0, 0.0}), second);
  const Eigen::Isometry3d T = knownTransform();
  std::unique_ptr<CathLab> lab = makeDirectSimulatedCathLab(sourceConfig("cathnav.toml"), sourceConfig("plant/default.toml"),
                                                            LabOptions{file, false, {}});
  {
    Console console(*lab);
    ASSERT_TRUE(console.loadAnatomyMesh(QString::fromStdString(first)));
    for (const auto& v : console.anatomyMesh()->vertices) ASSERT_TRUE(console.addRegistrationPair(v, T * v));
    ASSERT_TRUE(console.registerAnatomy());
    ASSERT_TRUE(console.loadAnatomyMesh(QString::fromStdString(second)));
    lab->shutdown();
  }
  lab.reset();
  session::SessionReader reader(file);
  EXPECT_EQ(reader.metaValue("anatomy.mesh_file"), second);
  EXPECT_EQ(reader.metaValue("anatomy.registration_text", "absent"), "");
  EXPECT_EQ(reader.metaValue("anatomy.fre_mm", "absent"), "");
}

TEST(ConsoleAnatomy, ThePanelLoadsRegistersAndShowsTheFre) {
  QSettings().clear();
  TempDir dir;
  const std::string mesh_path = (dir.path / "chamber.obj").string();
  // OBJ written by hand: the same box, 1-based indices.
  {
    const anatomy::TriangleMesh m = box({0.0, 0.0, 0.0});
    std::ofstream out(mesh_path);
    for (const auto& v : m.vertices) out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
    for (const auto& f : m.faces) out << "f " << f[0] + 1 << ' ' << f[1] + 1 << ' ' << f[2] + 1 << '\n';
  }
  auto lab = makeDirectSimulatedCathLab(sourceConfig("cathnav.toml"), sourceConfig("plant/default.toml"));
  Console console(*lab);
  MainWindow window(console);
  AnatomyPanel* panel = window.anatomyPanel();
  ASSERT_NE(panel, nullptr);
  auto* info = panel->findChild<QLabel*>(QStringLiteral("anatomyMeshInfo"));
  auto* fre = panel->findChild<QLabel*>(QStringLiteral("anatomyFre"));
  auto* reg_button = panel->findChild<QPushButton*>(QStringLiteral("anatomyRegister"));
  auto* tip_button = panel->findChild<QPushButton*>(QStringLiteral("anatomyAddTipPair"));
  auto* x = panel->findChild<QDoubleSpinBox*>(QStringLiteral("anatomyMeshX"));
  ASSERT_TRUE(info && fre && reg_button && tip_button && x);
  EXPECT_EQ(info->text(), QStringLiteral("no mesh loaded"));

  EXPECT_FALSE(panel->loadMeshFile(QString::fromStdString((dir.path / "none.obj").string())));
  EXPECT_TRUE(panel->statusText().contains(QStringLiteral("cannot load"))) << panel->statusText().toStdString();
  ASSERT_TRUE(panel->loadMeshFile(QString::fromStdString(mesh_path)));
  EXPECT_TRUE(info->text().contains(QStringLiteral("12 faces"))) << info->text().toStdString();
  EXPECT_TRUE(info->text().contains(QStringLiteral("closed"))) << info->text().toStdString();

  // Not connected: the tip button explains why there is no tracker point.
  x->setValue(40.0);
  EXPECT_DOUBLE_EQ(panel->meshPoint().x(), 40.0);
  QTest::mouseClick(tip_button, Qt::LeftButton);
  EXPECT_TRUE(panel->statusText().contains(QStringLiteral("no tracked tip"))) << panel->statusText().toStdString();
  EXPECT_TRUE(console.registrationPairs().empty());

  QTest::mouseClick(reg_button, Qt::LeftButton);
  EXPECT_TRUE(panel->statusText().contains(QStringLiteral("at least 3"))) << panel->statusText().toStdString();

  const Eigen::Isometry3d T = knownTransform();
  for (const auto& v : console.anatomyMesh()->vertices) ASSERT_TRUE(console.addRegistrationPair(v, T * v));
  QTest::mouseClick(reg_button, Qt::LeftButton);
  ASSERT_TRUE(console.anatomyRegistration());
  EXPECT_TRUE(fre->text().startsWith(QStringLiteral("FRE 0.00 mm"))) << fre->text().toStdString();
  auto* table = panel->findChild<QTableWidget*>(QStringLiteral("anatomyPairs"));
  ASSERT_NE(table, nullptr);
  ASSERT_EQ(table->rowCount(), 8);
  EXPECT_EQ(table->item(0, 3)->text(), QStringLiteral("0.00"));

  // A pick on the registered mesh comes back into the mesh frame through T⁻¹.
  const Eigen::Vector3d mesh_point(40.0, 12.0, 20.0);
  panel->onAnatomyPicked(T * mesh_point);
  EXPECT_LT((panel->meshPoint() - mesh_point).norm(), 0.01);  // the spin boxes hold 2 decimals
}

}  // namespace
}  // namespace cathnav::ui
