// GoogleTest main for the console's tests: one QApplication on Qt's offscreen platform (no
// display needed), and settings in a directory of this process's own, so that no test touches
// the operator's remembered layout and no two test processes running side by side (ctest -j,
// shards) overwrite each other's (a window closing in one saved its layout between another's
// save and restore).
#include <QApplication>
#include <QSettings>
#include <QStandardPaths>
#include <QTemporaryDir>

#include <cstdio>

#include <gtest/gtest.h>

// Qt 5.15's offscreen platform plugin never deletes its QScreen (and what hangs off it) when the
// QApplication goes away; LeakSanitizer reports those few hundred bytes at every exit, even of
// `--gtest_list_tests` at build time. Only these Qt-internal allocation sites are suppressed: a
// QObject of ours that leaks is still reported through its own allocation. The hook is read by
// LeakSanitizer only; in other builds it is an unused function.
extern "C" const char* __lsan_default_suppressions();
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libqoffscreen.so\n"
         "leak:QPlatformScreen::QPlatformScreen\n"
         "leak:QScreen::QScreen\n"
         "leak:QWindowSystemInterface::handleScreenAdded\n"
         "leak:QtSharedPointer::ExternalRefCountData::getAndRef\n"
         "leak:QObject::QObject\n";
}

int main(int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QStandardPaths::setTestModeEnabled(true);
  QTemporaryDir settings_dir;  // removed at exit
  if (!settings_dir.isValid()) {
    std::fprintf(stderr, "test_ui: cannot create a settings directory: %s\n", qPrintable(settings_dir.errorString()));
    return 2;
  }
  for (auto format : {QSettings::NativeFormat, QSettings::IniFormat}) {
    QSettings::setPath(format, QSettings::UserScope, settings_dir.path());
  }
  QApplication app(argc, argv);
  QApplication::setOrganizationName(QStringLiteral("CathNavTest"));
  QApplication::setApplicationName(QStringLiteral("test_ui"));
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
