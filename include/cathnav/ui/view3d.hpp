#pragma once
// The 3D view (§6.3.1: the operator must see where the catheter is relative to the anatomy):
// the catheter's model shape through the measured key positions, the sensor coils, the target
// and the planned path, the chamber surface of the simulator and the model's workspace
// envelope. Painted with QPainter through OrbitCamera's perspective projection — no OpenGL, so
// it renders identically on a workstation, under Xvfb and on Qt's offscreen platform (the
// widget tests and the screenshots use the very same code path; see docs/user-guide.md).
//
// Mouse: left-drag orbits, right- or middle-drag pans, the wheel zooms, Shift+click (or a
// double click) picks a target: on the registered anatomy mesh where the click's ray meets it,
// else on the plane through the view centre. Keys: arrows orbit,
// + / − zoom, A / L / S the named views anterior, lateral, superior, Home re-centres.
#include <QWidget>

#include <cstddef>
#include <optional>

#include <Eigen/Core>

#include "cathnav/app/control_status.hpp"
#include "cathnav/ui/cath_lab.hpp"
#include "cathnav/ui/scene_geometry.hpp"

namespace cathnav::ui {

class Console;

class View3D : public QWidget {
  Q_OBJECT
 public:
  explicit View3D(Console& console, QWidget* parent = nullptr);

  const OrbitCamera& camera() const { return camera_; }
  OrbitCamera& camera() { return camera_; }
  /// The shape drawn at the last snapshot (nullopt while the shaft coils are not tracked).
  const std::optional<CatheterShape>& catheter() const { return shape_; }
  bool showEnvelope() const { return show_envelope_; }
  bool showChamber() const { return show_chamber_; }
  /// The tracker point a click at the widget pixel picks: the anatomy hit (pickOnAnatomy) when
  /// the ray meets the registered mesh, else the point on the plane through the view centre.
  Eigen::Vector3d pickPoint(int x_px, int y_px) const;
  /// The nearest point where the camera ray through the pixel meets the registered anatomy mesh
  /// (tracker frame, mm); nullopt without a registered mesh or when the ray misses it.
  std::optional<Eigen::Vector3d> pickOnAnatomy(int x_px, int y_px) const;
  /// Faces of the registered mesh drawn at the last paint (every k-th face of a big mesh).
  std::size_t anatomyFacesDrawn() const { return anatomy_faces_drawn_; }
  /// The most faces painted per frame: a bigger mesh is drawn with a stride over its faces,
  /// which keeps a repaint within a few milliseconds (the view repaints at the tracker's rate).
  static constexpr std::size_t kMaxAnatomyFacesDrawn = 20000;
  QSize sizeHint() const override { return {640, 520}; }
  QSize minimumSizeHint() const override { return {240, 200}; }

 public slots:
  void setNamedView(cathnav::ui::NamedView view);
  void recenter();
  void setShowEnvelope(bool on);
  void setShowChamber(bool on);
  void onSnapshot(const cathnav::app::AppSnapshot& s);
  /// The console's anatomy changed (connected to Console::anatomyChanged): repaints, and frames
  /// the registered mesh when it has just appeared.
  void onAnatomyChanged();

 signals:
  /// The operator picked a target with Shift+click or a double click (tracker frame, mm).
  void targetPicked(const Eigen::Vector3d& target_mm);
  /// A Shift+click or double click hit the registered anatomy mesh (tracker frame, mm); sent
  /// before targetPicked, so that the anatomy panel can offer the point as a landmark.
  void anatomyPicked(const Eigen::Vector3d& point_tracker_mm);

 protected:
  void paintEvent(QPaintEvent* e) override;
  void resizeEvent(QResizeEvent* e) override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void mouseDoubleClickEvent(QMouseEvent* e) override;
  void wheelEvent(QWheelEvent* e) override;
  void keyPressEvent(QKeyEvent* e) override;

 private:
  Eigen::Vector3d sceneCentre() const;
  /// Emits the pick signals for a Shift+click or double click at the pixel.
  void pickAt(int x_px, int y_px);

  Console& console_;
  OrbitCamera camera_;
  std::optional<ChamberScene> chamber_;
  Polylines chamber_lines_;
  Polylines envelope_;
  std::optional<CatheterShape> shape_;
  app::AppSnapshot snap_;
  bool have_snap_ = false;
  bool stale_ = false;
  bool centred_ = false;
  bool show_envelope_ = true;
  bool show_chamber_ = true;
  bool had_registered_mesh_ = false;
  std::size_t anatomy_faces_drawn_ = 0;
  QString view_name_ = QStringLiteral("free");
  QPoint last_mouse_;
  Qt::MouseButton drag_button_ = Qt::NoButton;
};

}  // namespace cathnav::ui
