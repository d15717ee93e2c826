#include "cathnav/ui/view3d.hpp"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QWheelEvent>

#include <algorithm>
#include <cmath>
#include <vector>

#include "cathnav/anatomy/triangle_mesh.hpp"

#include "cathnav/model/kinematics.hpp"
#include "cathnav/ui/console.hpp"

namespace cathnav::ui {

namespace {

const QColor kBackground(16, 20, 26);
const QColor kChamber(200, 90, 90, 70);
const QColor kEnvelope(80, 140, 220, 45);
const QColor kShaft(235, 235, 235);
const QColor kTipSegment(255, 200, 60);
const QColor kTarget(255, 70, 70);
const QColor kPath(255, 220, 90);
// The registered anatomy: translucent so that the catheter inside the chamber stays visible.
constexpr int kAnatomyAlpha = 90;
const std::array<QColor, 3> kCoil{QColor(70, 210, 230), QColor(90, 230, 110), QColor(230, 100, 230)};

Eigen::Matrix3d rotationOf(const model::SensorPose& p) { return p.orientation.toRotationMatrix(); }

}  // namespace

View3D::View3D(Console& console, QWidget* parent) : QWidget(parent), console_(console) {
  setFocusPolicy(Qt::StrongFocus);
  setMouseTracking(false);
  setAttribute(Qt::WA_OpaquePaintEvent);
  setToolTip(tr("Left-drag: orbit · right-drag: pan · wheel: zoom · Shift+click or double-click: set target\n"
                "Keys: arrows orbit, +/- zoom, A/L/S anterior/lateral/superior, Home re-centre"));
  chamber_ = console_.lab().chamber();
  if (chamber_) chamber_lines_ = ellipsoidWireframe(chamber_->T_tracker_chamber, chamber_->semi_axes_mm);
  camera_.setViewport(width(), height());
  recenter();
  setNamedView(NamedView::Anterior);
  had_registered_mesh_ = console_.registeredMeshIndex() != nullptr;
  connect(&console_, &Console::anatomyChanged, this, &View3D::onAnatomyChanged);
}

void View3D::onAnatomyChanged() {
  const bool registered = console_.registeredMeshIndex() != nullptr;
  // Frame the anatomy once when it first appears in the tracker frame; later registrations
  // (a landmark more) keep the operator's view.
  if (registered && !had_registered_mesh_) recenter();
  had_registered_mesh_ = registered;
  update();
}

Eigen::Vector3d View3D::sceneCentre() const {
  if (chamber_) return chamber_->T_tracker_chamber.translation();
  if (shape_) return 0.5 * (shape_->o1_mm + shape_->o6_mm);
  return {0.0, 0.0, -200.0};
}

void View3D::recenter() {
  if (const anatomy::MeshIndex* mesh = console_.registeredMeshIndex()) {
    // The registered anatomy is what the operator navigates in: frame its bounding box.
    const anatomy::MeshBounds& b = mesh->bounds();
    camera_.setTarget(0.5 * (b.min + b.max));
    const double radius = std::max(5.0, 0.5 * (b.max - b.min).norm());
    camera_.setDistance(radius / std::tan(0.5 * 0.7) * 1.15);  // the camera's 0.7 rad field of view
    update();
    return;
  }
  // Frame the chamber and the catheter's base together when both are known.
  Eigen::Vector3d centre = sceneCentre();
  double radius = chamber_ ? chamber_->semi_axes_mm.maxCoeff() : 40.0;
  if (chamber_ && shape_) {
    const Eigen::Vector3d c = chamber_->T_tracker_chamber.translation();
    centre = 0.5 * (c + shape_->o1_mm);
    radius = std::max(radius, 0.5 * (c - shape_->o1_mm).norm() + radius);
  }
  camera_.setTarget(centre);
  camera_.setDistance(radius / std::tan(0.5 * 0.7) * 1.15);  // the camera's 0.7 rad field of view
  update();
}

void View3D::setNamedView(NamedView view) {
  const AnatomicalAxes axes = chamber_ ? chamber_->axes : AnatomicalAxes{};
  switch (view) {
    case NamedView::Anterior: camera_.lookFrom(axes.anterior, axes.superior); break;
    case NamedView::Lateral: camera_.lookFrom(axes.lateral, axes.superior); break;
    case NamedView::Superior: camera_.lookFrom(axes.superior, axes.anterior); break;
  }
  view_name_ = QString::fromLatin1(namedViewName(view));
  update();
}

void View3D::setShowEnvelope(bool on) {
  show_envelope_ = on;
  update();
}
void View3D::setShowChamber(bool on) {
  show_chamber_ = on;
  update();
}

void View3D::onSnapshot(const app::AppSnapshot& s) {
  snap_ = s;
  have_snap_ = true;
  shape_.reset();
  envelope_.clear();
  stale_ = s.has_frame && !console_.frameFresh();
  if (s.has_frame) {
    const auto base = s.frame.usablePose(app::SensorRole::Base);
    const auto tip = s.frame.usablePose(app::SensorRole::Tip);
    if (base && tip) {
      shape_ = catheterShape(*base, *tip, console_.calibration());
      if (show_envelope_) envelope_ = workspaceEnvelope(console_.config().catheter, shape_->o1_mm, rotationOf(*base), 12, 30);
    }
  }
  if (!centred_ && shape_) {
    centred_ = true;
    recenter();
  }
  update();
}

Eigen::Vector3d View3D::pickPoint(int x_px, int y_px) const {
  if (const auto hit = pickOnAnatomy(x_px, y_px)) return *hit;
  return camera_.unproject(x_px, y_px, camera_.target());
}

std::optional<Eigen::Vector3d> View3D::pickOnAnatomy(int x_px, int y_px) const {
  const anatomy::MeshIndex* mesh = console_.registeredMeshIndex();
  if (!mesh) return std::nullopt;
  // The camera ray through the pixel: from the eye through the pixel's point on the plane
  // through the view centre (never the eye itself, so the direction is not zero).
  const Eigen::Vector3d eye = camera_.eye();
  const Eigen::Vector3d direction = camera_.unproject(x_px, y_px, camera_.target()) - eye;
  if (!direction.allFinite() || direction.norm() < 1e-9) return std::nullopt;
  const auto hit = mesh->raycast(eye, direction);
  if (!hit) return std::nullopt;
  return hit->point;
}

void View3D::pickAt(int x_px, int y_px) {
  if (const auto hit = pickOnAnatomy(x_px, y_px)) {
    emit anatomyPicked(*hit);
    emit targetPicked(*hit);
    return;
  }
  emit targetPicked(camera_.unproject(x_px, y_px, camera_.target()));
}

void View3D::resizeEvent(QResizeEvent* e) {
  QWidget::resizeEvent(e);
  camera_.setViewport(width(), height());
}

void View3D::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), kBackground);
  p.setRenderHint(QPainter::Antialiasing, true);

  auto toQ = [&](const Eigen::Vector3d& x) -> std::optional<QPointF> {
    const auto sp = camera_.project(x);
    if (!sp) return std::nullopt;
    return QPointF(sp->x_px, sp->y_px);
  };
  auto drawPolyline = [&](const std::vector<Eigen::Vector3d>& pts) {
    QPainterPath path;
    bool pen_down = false;
    for (const auto& x : pts) {
      const auto q = toQ(x);
      if (!q) {
        pen_down = false;
        continue;
      }
      if (pen_down) path.lineTo(*q);
      else path.moveTo(*q);
      pen_down = true;
    }
    p.drawPath(path);
  };
  auto drawDot = [&](const Eigen::Vector3d& x, double r_px, const QColor& c) {
    if (const auto q = toQ(x)) {
      p.setPen(Qt::NoPen);
      p.setBrush(c);
      p.drawEllipse(*q, r_px, r_px);
      p.setBrush(Qt::NoBrush);
    }
  };
  auto label = [&](const Eigen::Vector3d& x, const QString& text, const QColor& c) {
    if (const auto q = toQ(x)) {
      p.setPen(c);
      p.drawText(*q + QPointF(6, -6), text);
    }
  };

  if (show_chamber_ && chamber_) {
    p.setPen(QPen(kChamber, 1.0));
    for (const auto& line : chamber_lines_) drawPolyline(line);
    for (const auto& lm : chamber_->landmarks) {
      drawDot(lm.wall_mm, 3.5, QColor(230, 150, 150));
      label(lm.wall_mm, QString::fromStdString(lm.name), QColor(230, 170, 170));
    }
  }
  if (show_envelope_) {
    p.setPen(QPen(kEnvelope, 1.0));
    for (const auto& line : envelope_) drawPolyline(line);
  }

  // The registered anatomy, under the catheter: flat-shaded translucent faces, far ones first
  // (painter's algorithm), shaded by how squarely each face looks at the camera.
  anatomy_faces_drawn_ = 0;
  if (const anatomy::MeshIndex* index = console_.registeredMeshIndex()) {
    const anatomy::TriangleMesh& mesh = index->mesh();
    const std::size_t n_faces = mesh.faces.size();
    const std::size_t stride = (n_faces + kMaxAnatomyFacesDrawn - 1) / kMaxAnatomyFacesDrawn;
    const Eigen::Vector3d forward = camera_.basis().col(2);
    struct DrawnFace {
      double depth;
      QPointF corners[3];
      int shade;
    };
    std::vector<DrawnFace> drawn;
    drawn.reserve(n_faces / std::max<std::size_t>(1, stride) + 1);
    for (std::size_t f = 0; f < n_faces; f += std::max<std::size_t>(1, stride)) {
      DrawnFace d{0.0, {}, 0};
      bool visible = true;
      for (int k = 0; k < 3 && visible; ++k) {
        const auto sp = camera_.project(mesh.vertices[mesh.faces[f][static_cast<std::size_t>(k)]]);
        if (!sp) {
          visible = false;
          break;
        }
        d.corners[k] = QPointF(sp->x_px, sp->y_px);
        d.depth += sp->depth_mm;
      }
      if (!visible) continue;
      const double facing = std::abs(anatomy::faceNormal(mesh, f).dot(forward));
      d.shade = static_cast<int>(70.0 + 150.0 * facing);
      drawn.push_back(d);
    }
    std::sort(drawn.begin(), drawn.end(), [](const DrawnFace& a, const DrawnFace& b) { return a.depth > b.depth; });
    p.setRenderHint(QPainter::Antialiasing, false);
    p.setPen(Qt::NoPen);
    for (const auto& d : drawn) {
      p.setBrush(QColor(d.shade, d.shade * 55 / 100, d.shade * 50 / 100, kAnatomyAlpha));
      p.drawPolygon(d.corners, 3);
    }
    p.setBrush(Qt::NoBrush);
    p.setRenderHint(QPainter::Antialiasing, true);
    anatomy_faces_drawn_ = drawn.size();
  }

  const auto target = console_.currentTarget_mm();
  if (shape_) {
    p.setPen(QPen(stale_ ? QColor(120, 120, 120) : kShaft, 5.0, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
    // The proximal shaft: the 25 mm behind O1, so that the view shows where the shaft comes from.
    drawPolyline({shape_->o1_mm - 25.0 * shape_->shaft_axis, shape_->o1_mm});
    drawPolyline(shape_->bend_mm);
    p.setPen(QPen(kTipSegment, 5.0, Qt::SolidLine, Qt::RoundCap));
    drawPolyline({shape_->o4_mm, shape_->o6_mm});
    drawDot(shape_->o1_mm, 3.0, kShaft);
    drawDot(shape_->o4_mm, 3.0, kShaft);
    drawDot(shape_->o6_mm, 4.5, kTipSegment);
    label(shape_->o1_mm, QStringLiteral("O1"), kShaft);
    label(shape_->o4_mm, QStringLiteral("O4"), kShaft);
    label(shape_->o6_mm, QStringLiteral("tip"), kTipSegment);
    if (target) {
      // The planned path of automatic navigation: the straight line the planner follows.
      p.setPen(QPen(kPath, 1.5, Qt::DashLine));
      drawPolyline({shape_->o6_mm, *target});
    }
  }
  if (have_snap_ && snap_.has_frame) {
    for (int i = 0; i < app::kSensorRoleCount; ++i) {
      const auto role = static_cast<app::SensorRole>(i);
      const auto pose = snap_.frame.usablePose(role);
      if (!pose) continue;
      const Eigen::Vector3d z = rotationOf(*pose).col(2);
      p.setPen(QPen(kCoil[i], 3.0, Qt::SolidLine, Qt::RoundCap));
      drawPolyline({pose->position_mm - 4.0 * z, pose->position_mm + 4.0 * z});
      label(pose->position_mm, QStringLiteral("S%1").arg(i + 1), kCoil[i]);
    }
  }
  if (target) {
    p.setPen(QPen(kTarget, 2.0));
    if (const auto q = toQ(*target)) {
      p.drawEllipse(*q, 8.0, 8.0);
      p.drawLine(*q - QPointF(12, 0), *q + QPointF(12, 0));
      p.drawLine(*q - QPointF(0, 12), *q + QPointF(0, 12));
      p.drawText(*q + QPointF(10, 16), tr("target"));
    }
  }

  // Orientation triad: the patient axes as the camera sees them.
  const AnatomicalAxes axes = chamber_ ? chamber_->axes : AnatomicalAxes{};
  const Eigen::Matrix3d b = camera_.basis();
  const QPointF o(width() - 60.0, height() - 60.0);
  auto axis = [&](const Eigen::Vector3d& d, const QString& name, const QColor& c) {
    const QPointF tip = o + QPointF(35.0 * d.dot(b.col(0)), -35.0 * d.dot(b.col(1)));
    p.setPen(QPen(c, 2.0));
    p.drawLine(o, tip);
    p.drawText(tip + QPointF(3, 3), name);
  };
  axis(axes.superior, tr("S"), QColor(240, 240, 120));
  axis(axes.lateral, tr("L"), QColor(120, 240, 240));
  axis(axes.anterior, tr("A"), QColor(240, 140, 240));

  // Scale bar and captions.
  p.setPen(QColor(200, 200, 200));
  const double px_per_10mm = 10.0 / camera_.mmPerPixelAtTarget();
  p.drawLine(QPointF(16, height() - 20.0), QPointF(16 + px_per_10mm, height() - 20.0));
  p.drawText(QPointF(16, height() - 26.0), tr("10 mm"));
  QFont f = p.font();
  f.setBold(true);
  p.setFont(f);
  p.drawText(QPointF(12, 20), tr("3D view — %1").arg(view_name_));
  f.setBold(false);
  p.setFont(f);
  if (stale_) {
    // The last known shape stays on screen, but marked: it is where the catheter WAS.
    QFont big = p.font();
    big.setBold(true);
    big.setPointSizeF(big.pointSizeF() * 1.6);
    p.setFont(big);
    p.setPen(QColor(255, 90, 90));
    p.drawText(rect().adjusted(0, 30, 0, 0), Qt::AlignHCenter | Qt::AlignTop, tr("TRACKING LOST — last known position"));
  } else if (!shape_) {
    p.setPen(QColor(255, 180, 80));
    p.drawText(rect(), Qt::AlignCenter, have_snap_ ? tr("shaft coils not tracked: no catheter shape") : tr("not connected"));
  }
  if (console_.hasAnatomyMesh() && !console_.registeredMeshIndex()) {
    p.setPen(QColor(230, 170, 170));
    p.drawText(rect().adjusted(90, 0, -90, -40), Qt::AlignHCenter | Qt::AlignBottom | Qt::TextWordWrap,
               tr("anatomy mesh loaded, not registered yet (Anatomy panel)"));
  }
  p.end();
  console_.notifyViewRendered();
}

void View3D::mousePressEvent(QMouseEvent* e) {
  setFocus(Qt::MouseFocusReason);
  last_mouse_ = e->pos();
  if (e->button() == Qt::LeftButton && (e->modifiers() & Qt::ShiftModifier)) {
    pickAt(e->pos().x(), e->pos().y());
    drag_button_ = Qt::NoButton;
    return;
  }
  drag_button_ = e->button();
}

void View3D::mouseMoveEvent(QMouseEvent* e) {
  const QPoint d = e->pos() - last_mouse_;
  last_mouse_ = e->pos();
  if (drag_button_ == Qt::LeftButton) {
    camera_.orbit(d.x(), d.y());
    view_name_ = QStringLiteral("free");
  } else if (drag_button_ == Qt::RightButton || drag_button_ == Qt::MiddleButton) {
    camera_.pan(d.x(), d.y());
  } else {
    return;
  }
  update();
}

void View3D::mouseReleaseEvent(QMouseEvent*) { drag_button_ = Qt::NoButton; }

void View3D::mouseDoubleClickEvent(QMouseEvent* e) {
  if (e->button() == Qt::LeftButton) pickAt(e->pos().x(), e->pos().y());
}

void View3D::wheelEvent(QWheelEvent* e) {
  const double steps = e->angleDelta().y() / 120.0;
  camera_.zoom(std::pow(0.85, steps));
  update();
}

void View3D::keyPressEvent(QKeyEvent* e) {
  switch (e->key()) {
    case Qt::Key_Left: camera_.orbit(-20, 0); view_name_ = QStringLiteral("free"); break;
    case Qt::Key_Right: camera_.orbit(20, 0); view_name_ = QStringLiteral("free"); break;
    case Qt::Key_Up: camera_.orbit(0, -20); view_name_ = QStringLiteral("free"); break;
    case Qt::Key_Down: camera_.orbit(0, 20); view_name_ = QStringLiteral("free"); break;
    case Qt::Key_Plus:
    case Qt::Key_Equal: camera_.zoom(0.85); break;
    case Qt::Key_Minus: camera_.zoom(1.0 / 0.85); break;
    case Qt::Key_A: setNamedView(NamedView::Anterior); return;
    case Qt::Key_L: setNamedView(NamedView::Lateral); return;
    case Qt::Key_S: setNamedView(NamedView::Superior); return;
    case Qt::Key_Home: recenter(); return;
    default: QWidget::keyPressEvent(e); return;
  }
  update();
}

}  // namespace cathnav::ui
