#include "cathnav/ui/anatomy_panel.hpp"

#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>

#include <cstddef>

#include "cathnav/ui/console.hpp"

namespace cathnav::ui {

namespace {

QString formatPoint(const Eigen::Vector3d& p) {
  return QStringLiteral("%1, %2, %3").arg(p.x(), 0, 'f', 1).arg(p.y(), 0, 'f', 1).arg(p.z(), 0, 'f', 1);
}

}  // namespace

AnatomyPanel::AnatomyPanel(Console& console, QWidget* parent) : QWidget(parent), console_(console) {
  auto* outer = new QVBoxLayout(this);

  auto* mesh_box = new QGroupBox(tr("Chamber mesh"));
  auto* ml = new QVBoxLayout(mesh_box);
  load_ = new QPushButton(tr("Load mesh…"));
  load_->setObjectName(QStringLiteral("anatomyLoad"));
  load_->setToolTip(tr("A surface exported from 3D Slicer's segmentation (STL, OBJ or PLY, in mm)"));
  connect(load_, &QPushButton::clicked, this, &AnatomyPanel::chooseMeshFile);
  mesh_info_ = new QLabel;
  mesh_info_->setObjectName(QStringLiteral("anatomyMeshInfo"));
  mesh_info_->setWordWrap(true);
  ml->addWidget(load_);
  ml->addWidget(mesh_info_);
  outer->addWidget(mesh_box);

  auto* pair_box = new QGroupBox(tr("Landmark pairs"));
  auto* pl = new QVBoxLayout(pair_box);
  auto* point_row = new QHBoxLayout;
  point_row->addWidget(new QLabel(tr("mesh point (mm)")));
  const char* names[3] = {"anatomyMeshX", "anatomyMeshY", "anatomyMeshZ"};
  for (int i = 0; i < 3; ++i) {
    auto* s = new QDoubleSpinBox;
    s->setObjectName(QString::fromLatin1(names[i]));
    s->setRange(-10000.0, 10000.0);
    s->setDecimals(2);
    s->setSingleStep(1.0);
    mesh_xyz_[i] = s;
    point_row->addWidget(s, 1);
  }
  pl->addLayout(point_row);
  add_tip_ = new QPushButton(tr("Use tip as tracker point"));
  add_tip_->setObjectName(QStringLiteral("anatomyAddTipPair"));
  add_tip_->setToolTip(tr("Touch the landmark with the catheter tip, then pair the mesh point above with where the tip is"));
  connect(add_tip_, &QPushButton::clicked, this, &AnatomyPanel::addTipPair);
  pl->addWidget(add_tip_);
  pairs_ = new QTableWidget(0, 4);
  pairs_->setObjectName(QStringLiteral("anatomyPairs"));
  pairs_->setHorizontalHeaderLabels({tr("#"), tr("mesh (mm)"), tr("tracker (mm)"), tr("residual (mm)")});
  pairs_->verticalHeader()->setVisible(false);
  pairs_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  pairs_->horizontalHeader()->setStretchLastSection(true);
  pairs_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  pairs_->setMinimumHeight(120);
  pl->addWidget(pairs_);
  auto* buttons = new QHBoxLayout;
  register_ = new QPushButton(tr("Register"));
  register_->setObjectName(QStringLiteral("anatomyRegister"));
  connect(register_, &QPushButton::clicked, this, &AnatomyPanel::registerNow);
  clear_ = new QPushButton(tr("Clear"));
  clear_->setObjectName(QStringLiteral("anatomyClear"));
  connect(clear_, &QPushButton::clicked, this, &AnatomyPanel::clearPairs);
  buttons->addWidget(register_);
  buttons->addWidget(clear_);
  pl->addLayout(buttons);
  outer->addWidget(pair_box);

  fre_ = new QLabel;
  fre_->setObjectName(QStringLiteral("anatomyFre"));
  QFont big = fre_->font();
  big.setBold(true);
  big.setPointSizeF(big.pointSizeF() * 1.3);
  fre_->setFont(big);
  outer->addWidget(fre_);
  status_ = new QLabel;
  status_->setObjectName(QStringLiteral("anatomyStatus"));
  status_->setWordWrap(true);
  outer->addWidget(status_);
  outer->addStretch(1);

  connect(&console_, &Console::anatomyChanged, this, &AnatomyPanel::refresh);
  refresh();
}

void AnatomyPanel::say(const QString& text, bool error) {
  status_->setText(text);
  status_->setStyleSheet(error ? QStringLiteral("color: #d04040;") : QString());
}

QString AnatomyPanel::statusText() const { return status_->text(); }

Eigen::Vector3d AnatomyPanel::meshPoint() const {
  return {mesh_xyz_[0]->value(), mesh_xyz_[1]->value(), mesh_xyz_[2]->value()};
}

void AnatomyPanel::setMeshPoint(const Eigen::Vector3d& mesh_mm) {
  for (int i = 0; i < 3; ++i) mesh_xyz_[i]->setValue(mesh_mm[i]);
}

bool AnatomyPanel::loadMeshFile(const QString& path) {
  QString error;
  if (!console_.loadAnatomyMesh(path, &error)) {
    say(error, true);
    return false;
  }
  say(tr("loaded %1: touch at least 3 landmarks with the tip, then Register").arg(QFileInfo(path).fileName()), false);
  return true;
}

void AnatomyPanel::chooseMeshFile() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Load chamber mesh"), QString(),
                                                    tr("Surface meshes (*.stl *.obj *.ply *.STL *.OBJ *.PLY);;All files (*)"));
  if (!path.isEmpty()) loadMeshFile(path);
}

bool AnatomyPanel::addTipPair() {
  QString error;
  if (!console_.hasAnatomyMesh()) {
    say(tr("load a mesh first: the landmark's mesh point is in that mesh's frame"), true);
    return false;
  }
  if (!console_.addRegistrationPairAtTip(meshPoint(), &error)) {
    say(error, true);
    return false;
  }
  say(tr("pair %1 added").arg(console_.registrationPairs().size()), false);
  return true;
}

bool AnatomyPanel::registerNow() {
  QString error;
  if (!console_.registerAnatomy(&error)) {
    say(error, true);
    return false;
  }
  say(tr("registered: the mesh is shown in the 3D view, Shift+click on it picks a target"), false);
  return true;
}

void AnatomyPanel::clearPairs() {
  console_.clearRegistrationPairs();
  say(tr("pairs cleared (the current registration stays until the next Register)"), false);
}

void AnatomyPanel::onAnatomyPicked(const Eigen::Vector3d& point_tracker_mm) {
  const auto& reg = console_.anatomyRegistration();
  if (!reg) return;
  const Eigen::Vector3d mesh_mm = reg->T_fixed_moving.inverse() * point_tracker_mm;
  setMeshPoint(mesh_mm);
  say(tr("mesh point %1 taken from the 3D view").arg(formatPoint(mesh_mm)), false);
}

void AnatomyPanel::refresh() {
  if (const auto* mesh = console_.anatomyMesh()) {
    const auto* index = console_.anatomyMeshIndex();
    mesh_info_->setText(tr("%1: %2 faces, %3 vertices, %4")
                            .arg(QString::fromStdString(mesh->name))
                            .arg(mesh->faces.size())
                            .arg(mesh->vertices.size())
                            .arg(index->closed() ? tr("closed") : tr("open surface")));
  } else {
    mesh_info_->setText(tr("no mesh loaded"));
  }
  const auto& pairs = console_.registrationPairs();
  const auto& reg = console_.anatomyRegistration();
  const bool residuals = console_.registrationFitsPairs() && reg->residuals_mm.size() == pairs.size();
  pairs_->setRowCount(static_cast<int>(pairs.size()));
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const int row = static_cast<int>(i);
    pairs_->setItem(row, 0, new QTableWidgetItem(QString::number(i + 1)));
    pairs_->setItem(row, 1, new QTableWidgetItem(formatPoint(pairs[i].mesh_mm)));
    pairs_->setItem(row, 2, new QTableWidgetItem(formatPoint(pairs[i].tracker_mm)));
    pairs_->setItem(row, 3, new QTableWidgetItem(residuals ? QString::number(reg->residuals_mm[i], 'f', 2) : QStringLiteral("—")));
  }
  if (reg) {
    fre_->setText(tr("FRE %1 mm (%2 landmarks)%3")
                      .arg(reg->fre_rms_mm, 0, 'f', 2)
                      .arg(reg->residuals_mm.size())
                      .arg(console_.registrationFitsPairs() ? QString() : tr(" — pairs changed since")));
  } else {
    fre_->setText(tr("FRE — (not registered)"));
  }
  register_->setEnabled(console_.hasAnatomyMesh());
  add_tip_->setEnabled(console_.hasAnatomyMesh());
}

}  // namespace cathnav::ui
