#pragma once
// The hardware connection dialog: `cathnav --hardware` asks for the serial ports the command
// line and the configuration's [devices] table left open, before anything is opened. The lists
// are the ports found on this machine (devices::listSerialPorts: /dev/serial/by-id names first);
// each box is editable for a port that is not plugged in yet. The console cannot change its cath
// lab while it runs, so the dialog comes before the window.
#include <QDialog>
#include <QString>

#include <string>
#include <vector>

class QComboBox;
class QDialogButtonBox;
class QLabel;

namespace cathnav::ui {

struct HardwarePorts {
  QString aurora;
  QString vxm;
  QString encoder;  ///< empty: no encoder interface
};

/// Why these ports cannot be used (empty when they can): the Aurora and the VXM are required,
/// every port named must be an absolute device path, and no two may be the same device.
QString hardwarePortsProblem(const HardwarePorts& p);

class ConnectionDialog : public QDialog {
  Q_OBJECT
 public:
  ConnectionDialog(const std::vector<std::string>& available, const HardwarePorts& initial, QWidget* parent = nullptr);

  HardwarePorts ports() const;
  /// What keeps OK disabled, in words (empty when OK is enabled).
  QString problemText() const;
  bool okEnabled() const;
  QComboBox* auroraBox() const { return aurora_; }
  QComboBox* vxmBox() const { return vxm_; }
  QComboBox* encoderBox() const { return encoder_; }

 private:
  void update();

  QComboBox* aurora_ = nullptr;
  QComboBox* vxm_ = nullptr;
  QComboBox* encoder_ = nullptr;
  QLabel* problem_ = nullptr;
  QDialogButtonBox* buttons_ = nullptr;
};

}  // namespace cathnav::ui
