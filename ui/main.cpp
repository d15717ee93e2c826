// cathnav: the interventionalist's console. Starts on the simulated cath lab in this process
// unless told otherwise; see docs/user-guide.md.
#include <QApplication>
#include <QCommandLineParser>
#include <QMessageBox>
#include <QSettings>
#include <QTimer>

#include <cstdio>
#include <memory>
#include <stdexcept>

#include "cathnav/config/app_config.hpp"
#include "cathnav/devices/serial_ports.hpp"
#include "cathnav/ui/anatomy_panel.hpp"
#include "cathnav/ui/cath_lab.hpp"
#include "cathnav/ui/connection_dialog.hpp"
#include "cathnav/ui/console.hpp"
#include "cathnav/ui/demo_driver.hpp"
#include "cathnav/ui/main_window.hpp"
#include "cathnav/ui/screenshot_tour.hpp"

using namespace cathnav::ui;

int main(int argc, char** argv) {
  QApplication app(argc, argv);
  QApplication::setOrganizationName(QStringLiteral("CathNav"));
  QApplication::setApplicationName(QStringLiteral("cathnav"));
  QApplication::setApplicationVersion(QStringLiteral("0.1.0"));

  QCommandLineParser cli;
  cli.setApplicationDescription(QStringLiteral("CathNav console (robot-assisted intracardiac catheter navigation)"));
  cli.addHelpOption();
  cli.addVersionOption();
  const QCommandLineOption config_opt(QStringLiteral("config"), QStringLiteral("controller configuration (TOML)"),
                                      QStringLiteral("file"), QString::fromStdString(defaultAppConfigPath()));
  const QCommandLineOption plant_opt(QStringLiteral("plant"), QStringLiteral("simulated plant (TOML)"), QStringLiteral("file"),
                                     QString::fromStdString(defaultPlantConfigPath()));
  const QCommandLineOption hardware_opt(QStringLiteral("hardware"),
                                        QStringLiteral("use the Aurora and VXM on the serial ports named by --aurora, --vxm"));
  const QCommandLineOption aurora_opt(QStringLiteral("aurora"), QStringLiteral("the Aurora's serial port"), QStringLiteral("dev"));
  const QCommandLineOption vxm_opt(QStringLiteral("vxm"), QStringLiteral("the VXM pair's serial port"), QStringLiteral("dev"));
  const QCommandLineOption encoder_opt(QStringLiteral("encoder"), QStringLiteral("the encoder interface's serial port (optional)"),
                                       QStringLiteral("dev"));
  const QCommandLineOption direct_opt(QStringLiteral("direct-sim"),
                                      QStringLiteral("the lighter simulator: devices straight on the plant, no wire protocol"));
  const QCommandLineOption connect_opt(QStringLiteral("connect"), QStringLiteral("connect at start-up"));
  const QCommandLineOption demo_opt(QStringLiteral("demo"), QStringLiteral("navigate to each landmark in turn (implies --connect)"));
  const QCommandLineOption all_opt(QStringLiteral("all-panels"), QStringLiteral("open every panel at once"));
  const QCommandLineOption perf_opt(QStringLiteral("perf-log"), QStringLiteral("write the console's counters as CSV"),
                                    QStringLiteral("file"));
  const QCommandLineOption perf_interval_opt(QStringLiteral("perf-interval"), QStringLiteral("seconds between counter rows"),
                                             QStringLiteral("s"), QStringLiteral("10"));
  const QCommandLineOption run_for_opt(QStringLiteral("run-for"), QStringLiteral("quit after this many seconds"),
                                       QStringLiteral("s"));
  const QCommandLineOption shot_opt(QStringLiteral("screenshot"),
                                    QStringLiteral("save the window as PNG at a time, e.g. nav.png@40 (repeatable)"),
                                    QStringLiteral("file@s"));
  const QCommandLineOption calib_opt(QStringLiteral("calibration-wizard"), QStringLiteral("open the calibration wizard"));
  const QCommandLineOption engineer_opt(QStringLiteral("engineer"), QStringLiteral("engineer mode (VXM console)"));
  const QCommandLineOption tour_opt(QStringLiteral("tour"),
                                    QStringLiteral("walk the user guide's steps and save screenshots into a directory, then quit"),
                                    QStringLiteral("dir"));
  const QCommandLineOption playback_opt(QStringLiteral("playback"),
                                       QStringLiteral("open a recorded session for playback (the robot is not commanded)"),
                                       QStringLiteral("file"));
  const QCommandLineOption record_opt(QStringLiteral("record"),
                                      QStringLiteral("record the session into this file (default: a new file in the session directory)"),
                                      QStringLiteral("file"));
  const QCommandLineOption igtl_opt(QStringLiteral("igtl"),
                                    QStringLiteral("run the OpenIGTLink server (docs/interop.md) whatever [igtl] enabled says"));
  const QCommandLineOption mesh_opt(QStringLiteral("mesh"),
                                    QStringLiteral("load a chamber mesh (STL, OBJ or PLY, mm) for landmark registration"),
                                    QStringLiteral("file"));
  const QCommandLineOption no_record_opt(QStringLiteral("no-record"), QStringLiteral("do not record this session"));
  const QCommandLineOption fresh_opt(QStringLiteral("default-layout"), QStringLiteral("ignore the remembered window layout"));
  for (const auto* o : {&config_opt, &plant_opt, &hardware_opt, &aurora_opt, &vxm_opt, &encoder_opt, &direct_opt, &connect_opt, &demo_opt, &all_opt, &perf_opt, &perf_interval_opt,
                        &run_for_opt, &shot_opt, &calib_opt, &engineer_opt, &tour_opt, &fresh_opt, &playback_opt, &record_opt, &no_record_opt, &igtl_opt, &mesh_opt})
    cli.addOption(*o);
  cli.process(app);

  std::unique_ptr<CathLab> lab;
  try {
    const std::string cfg = cli.value(config_opt).toStdString();
    // Every console session is recorded (issue 7) unless the user says otherwise.
    const std::string record = cli.isSet(no_record_opt) ? std::string()
                               : cli.isSet(record_opt)  ? cli.value(record_opt).toStdString()
                                                        : defaultSessionPath();
    LabOptions lo;
    lo.record_path = record;
    lo.igtl = cli.isSet(igtl_opt);
    if (cli.isSet(hardware_opt)) {
      // Ports: the command line, else the configuration's [devices], else the connection dialog
      // (prefilled with what was chosen last time on this machine).
      const cathnav::config::AppConfig app_cfg = cathnav::config::loadAppConfig(cfg);
      HardwarePorts ports;
      ports.aurora = cli.isSet(aurora_opt) ? cli.value(aurora_opt) : QString::fromStdString(app_cfg.devices.aurora_port);
      ports.vxm = cli.isSet(vxm_opt) ? cli.value(vxm_opt) : QString::fromStdString(app_cfg.devices.vxm_port);
      ports.encoder = cli.isSet(encoder_opt) ? cli.value(encoder_opt) : QString::fromStdString(app_cfg.devices.encoder_port);
      if (ports.aurora.isEmpty() || ports.vxm.isEmpty()) {
        QSettings remembered;
        if (ports.aurora.isEmpty()) ports.aurora = remembered.value(QStringLiteral("hardware/aurora_port")).toString();
        if (ports.vxm.isEmpty()) ports.vxm = remembered.value(QStringLiteral("hardware/vxm_port")).toString();
        if (ports.encoder.isEmpty()) ports.encoder = remembered.value(QStringLiteral("hardware/encoder_port")).toString();
        ConnectionDialog dialog(cathnav::devices::listSerialPorts(), ports);
        if (dialog.exec() != QDialog::Accepted) {
          std::fprintf(stderr, "cathnav: no hardware ports chosen\n");
          return 2;
        }
        ports = dialog.ports();
        remembered.setValue(QStringLiteral("hardware/aurora_port"), ports.aurora);
        remembered.setValue(QStringLiteral("hardware/vxm_port"), ports.vxm);
        remembered.setValue(QStringLiteral("hardware/encoder_port"), ports.encoder);
      }
      const QString problem = hardwarePortsProblem(ports);
      if (!problem.isEmpty()) throw std::runtime_error("hardware ports: " + problem.toStdString());
      lab = makeHardwareCathLab(cfg, ports.aurora.toStdString(), ports.vxm.toStdString(), ports.encoder.toStdString(), lo);
    } else if (cli.isSet(direct_opt)) {
      lab = makeDirectSimulatedCathLab(cfg, cli.value(plant_opt).toStdString(), lo);
    } else {
      lab = makeSimulatedCathLab(cfg, cli.value(plant_opt).toStdString(), lo);
    }
    if (!record.empty()) std::fprintf(stderr, "cathnav: recording this session to %s\n", record.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cathnav: %s\n", e.what());
    QMessageBox::critical(nullptr, QStringLiteral("CathNav"), QStringLiteral("Cannot start: %1").arg(QString::fromUtf8(e.what())));
    return 2;
  }

  if (cli.isSet(fresh_opt)) {
    // The window's remembered layout goes; the hardware ports chosen in the dialog stay.
    QSettings settings;
    for (const QString& key : settings.allKeys()) {
      if (!key.startsWith(QStringLiteral("hardware/"))) settings.remove(key);
    }
  }
  Console console(*lab);
  MainWindow window(console);
  if (cli.isSet(perf_opt)) console.setPerfLog(cli.value(perf_opt), cli.value(perf_interval_opt).toDouble());
  else console.setPerfLogInterval(cli.value(perf_interval_opt).toDouble());
  if (cli.isSet(engineer_opt)) window.setEngineerMode(true);
  if (cli.isSet(all_opt)) window.showAllPanels();
  window.show();
  console.startTimer();

  DemoDriver demo(console);
  QObject::connect(&demo, &DemoDriver::note, &console, &Console::operatorMessage);
  if (cli.isSet(demo_opt)) demo.start();
  else if (cli.isSet(connect_opt)) console.connectLab();
  if (cli.isSet(calib_opt)) window.openCalibrationWizard();
  if (cli.isSet(mesh_opt) && !window.anatomyPanel()->loadMeshFile(cli.value(mesh_opt))) {
    // A bad file is said on stderr and in the anatomy panel; the console runs without a mesh.
    std::fprintf(stderr, "cathnav: %s\n", qPrintable(window.anatomyPanel()->statusText()));
  }
  if (cli.isSet(playback_opt)) {
    // A bad file is said in the status bar and on stderr; the console stays live.
    if (window.openPlaybackFile(cli.value(playback_opt))) console.playbackPlay();
    else std::fprintf(stderr, "cathnav: %s\n", qPrintable(window.statusMessageText()));
  }
  ScreenshotTour tour(window, cli.value(tour_opt));
  if (cli.isSet(tour_opt)) {
    window.resize(1600, 1000);
    window.showAllPanels();
    QObject::connect(&tour, &ScreenshotTour::finished, &window, [&window](bool ok) {
      std::fprintf(stderr, "cathnav tour: %s\n", ok ? "complete" : "finished with problems");
      window.close();
    });
    tour.start();
  }

  for (const QString& spec : cli.values(shot_opt)) {
    const int at = spec.lastIndexOf(QLatin1Char('@'));
    const QString file = at > 0 ? spec.left(at) : spec;
    const double t_s = at > 0 ? spec.mid(at + 1).toDouble() : 5.0;
    QTimer::singleShot(static_cast<int>(t_s * 1000), &window, [&window, file] {
      const bool ok = window.grab().save(file, "PNG");
      std::fprintf(stderr, "cathnav: screenshot %s %s\n", qPrintable(file), ok ? "written" : "FAILED");
    });
  }
  if (cli.isSet(run_for_opt)) {
    QTimer::singleShot(static_cast<int>(cli.value(run_for_opt).toDouble() * 1000), &window, [&] {
      std::fprintf(stderr, "cathnav: %s\n", perfLogLine(console.perf()).c_str());
      std::fprintf(stderr, "cathnav: demo reached %d of %d targets\n", demo.targetsReached(), demo.targetsTried());
      window.close();
    });
  }
  const int rc = QApplication::exec();
  console.stopTimer();
  lab->shutdown();
  return rc;
}
