#include "cathnav/ui/connection_dialog.hpp"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QVBoxLayout>

#include "cathnav/config/app_config.hpp"

namespace cathnav::ui {

QString hardwarePortsProblem(const HardwarePorts& p) {
  // The rules are the configuration's (config::devicePortsProblem), so a port the [devices] table
  // accepts is one the dialog accepts and the other way round.
  config::DevicesConfig d;
  d.aurora_port = p.aurora.toStdString();
  d.vxm_port = p.vxm.toStdString();
  d.encoder_port = p.encoder.toStdString();
  const auto problem = config::devicePortsProblem(d, true);
  return problem ? QString::fromStdString(problem->message) : QString();
}

namespace {
QComboBox* portBox(const std::vector<std::string>& available, const QString& initial, bool optional, QWidget* parent) {
  auto* box = new QComboBox(parent);
  box->setEditable(true);
  box->setInsertPolicy(QComboBox::NoInsert);
  box->setMinimumContentsLength(40);
  if (optional) box->addItem(QString());
  for (const auto& p : available) box->addItem(QString::fromStdString(p));
  box->setCurrentText(initial);
  box->lineEdit()->setPlaceholderText(optional ? QObject::tr("none") : QObject::tr("/dev/…"));
  return box;
}
}  // namespace

ConnectionDialog::ConnectionDialog(const std::vector<std::string>& available, const HardwarePorts& initial, QWidget* parent)
    : QDialog(parent) {
  setWindowTitle(tr("CathNav — connect to the hardware"));
  auto* layout = new QVBoxLayout(this);
  auto* intro = new QLabel(tr("The serial ports of the NDI Aurora and the Velmex VXM pair (and of the encoder interface, "
                              "if there is one). Names under /dev/serial/by-id stay the same when the cables are "
                              "plugged in another order."),
                           this);
  intro->setWordWrap(true);
  layout->addWidget(intro);
  auto* form = new QFormLayout;
  aurora_ = portBox(available, initial.aurora, false, this);
  vxm_ = portBox(available, initial.vxm, false, this);
  encoder_ = portBox(available, initial.encoder, true, this);
  form->addRow(tr("&Aurora (SCU):"), aurora_);
  form->addRow(tr("&VXM pair:"), vxm_);
  form->addRow(tr("&Encoder interface:"), encoder_);
  layout->addLayout(form);
  if (available.empty()) {
    auto* none = new QLabel(tr("No serial port was found on this machine: type the path, or plug the adapters in and "
                               "start again."),
                            this);
    none->setWordWrap(true);
    layout->addWidget(none);
  }
  problem_ = new QLabel(this);
  problem_->setStyleSheet(QStringLiteral("color: #b00020;"));
  layout->addWidget(problem_);
  buttons_ = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  buttons_->button(QDialogButtonBox::Ok)->setText(tr("&Connect"));
  layout->addWidget(buttons_);
  connect(buttons_, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(buttons_, &QDialogButtonBox::rejected, this, &QDialog::reject);
  for (QComboBox* box : {aurora_, vxm_, encoder_}) {
    connect(box, &QComboBox::currentTextChanged, this, [this] { update(); });
  }
  update();
}

HardwarePorts ConnectionDialog::ports() const {
  return {aurora_->currentText().trimmed(), vxm_->currentText().trimmed(), encoder_->currentText().trimmed()};
}

QString ConnectionDialog::problemText() const { return problem_->text(); }

bool ConnectionDialog::okEnabled() const { return buttons_->button(QDialogButtonBox::Ok)->isEnabled(); }

void ConnectionDialog::update() {
  const QString problem = hardwarePortsProblem(ports());
  problem_->setText(problem);
  buttons_->button(QDialogButtonBox::Ok)->setEnabled(problem.isEmpty());
}

}  // namespace cathnav::ui
