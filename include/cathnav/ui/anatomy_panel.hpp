#pragma once
// Anatomy panel (issue 8): load a chamber mesh exported by 3D Slicer's segmentation (STL, OBJ,
// PLY), pair landmarks on it with the same points touched by the tracked tip, register the mesh
// to the Aurora frame and show the fiducial registration error with each landmark's residual.
// The panel only edits the Console's state and shows it; the registration itself lives in the
// Console (and is recorded into the session there).
//
// A landmark's mesh point is typed into the three spin boxes (e.g. read off Slicer's markups
// in the same frame as the exported mesh) or, once a registration exists, filled in by a
// Shift+click on the mesh in the 3D view (the hit taken back into the mesh frame).
#include <QWidget>

#include <Eigen/Core>

class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QTableWidget;

namespace cathnav::ui {

class Console;

class AnatomyPanel : public QWidget {
  Q_OBJECT
 public:
  explicit AnatomyPanel(Console& console, QWidget* parent = nullptr);

  /// Loads a mesh through the console; shows the outcome in the panel's status line.
  bool loadMeshFile(const QString& path);
  /// The mesh point the spin boxes hold (mesh frame, mm).
  Eigen::Vector3d meshPoint() const;
  void setMeshPoint(const Eigen::Vector3d& mesh_mm);
  /// The panel's last message (what was done or why it was refused).
  QString statusText() const;

 public slots:
  /// Asks for a file (Load mesh…), then loadMeshFile.
  void chooseMeshFile();
  /// Pairs the spin boxes' mesh point with the tip where it is now.
  bool addTipPair();
  bool registerNow();
  void clearPairs();
  /// A pick on the registered mesh in the 3D view (tracker frame): its mesh-frame point goes
  /// into the spin boxes, ready to be paired with the tip for a refined registration.
  void onAnatomyPicked(const Eigen::Vector3d& point_tracker_mm);
  /// Rebuilds the labels and the table from the console (Console::anatomyChanged).
  void refresh();

 private:
  void say(const QString& text, bool error);

  Console& console_;
  QPushButton* load_ = nullptr;
  QLabel* mesh_info_ = nullptr;
  QDoubleSpinBox* mesh_xyz_[3] = {nullptr, nullptr, nullptr};
  QPushButton* add_tip_ = nullptr;
  QPushButton* register_ = nullptr;
  QPushButton* clear_ = nullptr;
  QTableWidget* pairs_ = nullptr;
  QLabel* fre_ = nullptr;
  QLabel* status_ = nullptr;
};

}  // namespace cathnav::ui
