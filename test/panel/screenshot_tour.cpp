// RViz itself (the same start-up as the rviz executable) plus a screenshot tour of the
// "ATOM Calibration" panel, for test/ros/panel_screenshots.test and the docs: once the panel's
// config has loaded, each tab is shown in turn and saved as panel_<n>_<tab>.png (the panel) and
// rviz_<n>_<tab>.png (the screen) into $ATOM_PANEL_SCREENSHOT_DIR; then collection 004 (or the last) selected in
// the Collect Data tree (4_collect_data_selected). The panel itself knows
// nothing of this: the tour finds it among RViz's widgets.
#include <QApplication>

#include <algorithm>
#include <QDir>
#include <QDockWidget>
#include <QElapsedTimer>
#include <QLabel>
#include <QScreen>
#include <QTabWidget>
#include <QTimer>
#include <QTreeWidget>

#include <ros/console.h>
#include <rviz/visualizer_app.h>

namespace
{
constexpr int kMaxWaitMs = 20000;   // for the config (loaded asynchronously)
constexpr int kMinWaitMs = 5000;    // give the back ends a moment to answer
constexpr int kPerTabMs = 1500;
constexpr int kSettleMs = 1200;

QWidget* findPanel()
{
  for (QWidget* top : QApplication::topLevelWidgets())
    for (QWidget* w : top->findChildren<QWidget*>())
      if (QString(w->metaObject()->className()) == "atom_rviz_calibration::CalibrationPanel")
        return w;
  return nullptr;
}

void saveShots(QWidget* panel, const QString& dir, const QString& stem)
{
  const QString panel_file = QDir(dir).filePath(QStringLiteral("panel_%1.png").arg(stem));
  const QString screen_file = QDir(dir).filePath(QStringLiteral("rviz_%1.png").arg(stem));
  const bool panel_ok = panel->grab().save(panel_file);
  QScreen* screen = QGuiApplication::primaryScreen();
  const bool screen_ok = screen && screen->grabWindow(0).save(screen_file);
  ROS_INFO("ATOM Calibration panel: screenshot %s (%s), %s (%s)", panel_file.toStdString().c_str(),
           panel_ok ? "ok" : "FAILED", screen_file.toStdString().c_str(), screen_ok ? "ok" : "FAILED");
}

/** After the tabs: a collection selected in the Collect Data tree (the fifth, or the last; the panel shows it in RViz). */
void views(QWidget* panel, QTabWidget* tabs, const QString& dir)
{
  tabs->setCurrentIndex(2);
  if (auto* tree = panel->findChild<QTreeWidget*>("collectionsTree"))
    if (tree->topLevelItemCount() > 0)
    {
      QTreeWidgetItem* item = tree->topLevelItem(std::min(4, tree->topLevelItemCount() - 1));
      tree->setFocus();
      tree->setCurrentItem(item);
      tree->scrollToItem(item);
    }
  QTimer::singleShot(3 * kSettleMs, tabs, [panel, tabs, dir]() {
    saveShots(panel, dir, "4_collect_data_selected");
    ROS_INFO("ATOM Calibration panel: screenshot tour done");
  });
}

void takeScreenshot(QWidget* panel, QTabWidget* tabs, const QString& dir, int tab)
{
  const QString name = tabs->tabText(tab).toLower().replace(' ', '_');
  saveShots(panel, dir, QStringLiteral("%1_%2").arg(tab).arg(name));
  if (tab == tabs->count() - 1)
  {
    // The layout as it came out: the window and every dock (a collapsed dock is a title bar).
    QWidget* window = panel->window();
    ROS_INFO("ATOM Calibration panel: window %dx%d", window->width(), window->height());
    for (QDockWidget* dock : window->findChildren<QDockWidget*>())
      ROS_INFO("ATOM Calibration panel: dock '%s' %dx%d%s", dock->windowTitle().toStdString().c_str(), dock->width(),
               dock->height(), dock->isVisible() ? "" : " hidden");
    views(panel, tabs, dir);
  }
}

void startTour(const QString& dir)
{
  QDir().mkpath(dir);
  auto* clock = new QElapsedTimer;
  clock->start();
  auto* wait = new QTimer(qApp);
  QObject::connect(wait, &QTimer::timeout, [wait, clock, dir]() {
    QWidget* panel = findPanel();
    auto* tabs = panel ? panel->findChild<QTabWidget*>("tabs") : nullptr;
    auto* file = panel ? panel->findChild<QLabel*>("fileLabel") : nullptr;
    const bool loaded = file && !file->text().contains("(none loaded)");
    if (clock->elapsed() < kMinWaitMs || (!loaded && clock->elapsed() < kMaxWaitMs))
      return;
    wait->stop();
    wait->deleteLater();
    delete clock;
    if (!tabs)
    {
      ROS_ERROR("ATOM Calibration panel: not found among RViz's widgets, no screenshot FAILED");
      return;
    }
    for (int tab = 0; tab < tabs->count(); ++tab)
      QTimer::singleShot(kPerTabMs * tab, tabs, [panel, tabs, dir, tab]() {
        tabs->setCurrentIndex(tab);
        QTimer::singleShot(kSettleMs, tabs, [panel, tabs, dir, tab]() { takeScreenshot(panel, tabs, dir, tab); });
      });
  });
  wait->start(250);
}
}  // namespace

int main(int argc, char** argv)
{
  QApplication app(argc, argv);
  rviz::VisualizerApp rviz_app;
  rviz_app.setApp(&app);
  if (!rviz_app.init(argc, argv))
    return 1;
  const QString dir = QString::fromLocal8Bit(qgetenv("ATOM_PANEL_SCREENSHOT_DIR"));
  if (!dir.isEmpty())
    startTour(dir);
  return app.exec();
}
