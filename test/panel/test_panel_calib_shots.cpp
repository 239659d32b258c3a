// Screenshots of the Calibration and Configuration tabs' newer views for docs/screenshots/, taken
// when ATOM_PANEL_SHOTS names a folder (run the test binary with -platform xcb on an Xvfb display:
// each view is shown in a 560 x 800 window, the width of the docked panel, and the screen is
// captured with ImageMagick's import). Each shot is checked to exist and not be blank.
#include <gtest/gtest.h>

#include <QAction>
#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QFile>
#include <QImage>
#include <QLabel>
#include <QLineEdit>
#include <QProcess>
#include <QPushButton>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QTest>

#include <functional>

#include <std_srvs/Trigger.h>

#include "atom_rviz_calibration/tabs/calibration/calibration_tab.h"
#include "atom_rviz_calibration/tabs/configuration/config_joints.h"
#include "atom_rviz_calibration/tabs/configuration/configuration_tab.h"
#include "atom_rviz_calibration/tabs/configuration/node_reload.h"
#include "atom_rviz_calibration/tabs/configuration/printable_target.h"
#include "config_fixture.h"
#include "panel_fakes.h"
#include "panel_test_utils.h"

#if __has_include(<atom_rviz_calibration/ShowCollection.h>)
#include <atom_rviz_calibration/ShowCollection.h>
#endif

using namespace atom_rviz_calibration;
using namespace panel_test;

namespace
{
constexpr int kWidth = 560, kHeight = 800;

class Shots : public ConfigFileTest
{
protected:
  void SetUp() override
  {
    out_ = qEnvironmentVariable("ATOM_PANEL_SHOTS");
    if (out_.isEmpty() || QGuiApplication::platformName() != "xcb")
      GTEST_SKIP() << "set ATOM_PANEL_SHOTS and run with -platform xcb on an X display";
    ConfigFileTest::SetUp();
    QDir().mkpath(out_);
  }
  /** Show @p w, run @p then (e.g. open a pop-up), capture the screen's top left as @p name.png. */
  void shoot(QWidget* w, const QString& name, const std::function<void()>& then = {})
  {
    w->setWindowFlags(Qt::FramelessWindowHint);
    w->resize(kWidth, kHeight);
    w->move(0, 0);
    w->show();
    w->raise();
    pump(500);
    if (then)
      then();
    pump(500);
    const QString file = QDir(out_).filePath(name + ".png");
    QFile::remove(file);
    const int rc = QProcess::execute("import", { "-window", "root", "-crop",
                                                 QStringLiteral("%1x%2+0+0").arg(kWidth).arg(kHeight), file });
    ASSERT_EQ(rc, 0) << "import failed for " << file;
    const QImage img(file);
    ASSERT_EQ(img.width(), kWidth) << file;
    // Not blank: more than a few colours.
    QSet<QRgb> colours;
    for (int y = 0; y < img.height(); y += 7)
      for (int x = 0; x < img.width(); x += 7)
        colours.insert(img.pixel(x, y));
    EXPECT_GT(colours.size(), 8) << file << " looks blank";
    w->hide();
  }
  QString out_;
};
}  // namespace

TEST_F(Shots, CalibrationResults)
{
  QTemporaryDir dir;
  const QString dataset = dir.filePath("dataset.json"), truth = dir.filePath("ground_truth.json");
  for (const QString& f : { dataset, truth })
  {
    QFile file(f);
    ASSERT_TRUE(file.open(QIODevice::WriteOnly));
    file.write("{}");
  }
#if __has_include(<atom_rviz_calibration/ShowCollection.h>)
  const boost::function<bool(ShowCollection::Request&, ShowCollection::Response&)> answer =
      [](ShowCollection::Request&, ShowCollection::Response& res) {
        res.success = true;
        res.message = "hand_camera and world_camera images with the reprojected corners, lidar3d's points by residual, "
                      "initial and calibrated frames";
        return true;
      };
  ros::ServiceServer show = ros::NodeHandle().advertiseService(std::string("/collect_data/show_collection"), answer);
#endif
  qputenv("FAKE_CALIBRATE_FLAGS", "with-rv");
  CalibrationTab tab;
  tab.setCalibrateCommand(QString::fromStdString(g_fake_calibrate), {});
  ASSERT_TRUE(waitFor([&]() { return tab.flagsDone(); }, 15000));
  qunsetenv("FAKE_CALIBRATE_FLAGS");
  ConfigSummary summary = demoSummary();
  summary.description_path = "/opt/robot/urdf/demo_robot.urdf";
  tab.setConfig(summary);
  tab.setDataset({ "000", "001", "002", "003" }, dataset, truth);
  tab.setSelectedCollection("002");
  QTest::mouseClick(child<QCheckBox>(&tab, "liveViewCheck"), Qt::LeftButton);
  QTest::mouseClick(child<QPushButton>(&tab, "calibrateButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return !tab.running(); }, 10000));
  ASSERT_TRUE(waitFor([&]() { return child<QLabel>(&tab, "resultsRvizNote")->text().contains("RViz shows"); }, 5000))
      << child<QLabel>(&tab, "resultsRvizNote")->text();
  shoot(&tab, "calibration_results_quality");

  qputenv("FAKE_CALIBRATE_VERDICT", "not_converged");
  QTest::mouseClick(child<QPushButton>(&tab, "calibrateButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return !tab.running(); }, 10000));
  qunsetenv("FAKE_CALIBRATE_VERDICT");
  shoot(&tab, "calibration_not_converged");
}

TEST_F(Shots, ConfigurationViews)
{
  auto trigger = [](const std::string& name, bool ok, const std::string& message) {
    return ros::NodeHandle().advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
        name, [ok, message](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
          res.success = ok;
          res.message = message;
          return true;
        });
  };
  ros::ServiceServer a = trigger("/collect_data/reload_config", true, "reloaded: world_link changed");
  ros::ServiceServer b = trigger("/set_initial_estimate/reload_config", false, "cannot apply live: the sensors changed");
  ConfigurationTab tab;
  load(tab);
  auto* tabs = child<QTabWidget>(&tab, "subTabs");
  ASSERT_TRUE(waitFor([&]() { return child<QComboBox>(&tab, "jointNameCombo")->count() > 0; }, 8000));
  tabs->setCurrentWidget(tab.jointsPage());
  tab.jointsPage()->addTransform("board_mount", "ee_link", "");
  ASSERT_TRUE(waitFor([&]() { return tab.jointsPage()->markedRows() == 1; }, 8000));
  shoot(&tab, "configuration_joints_transforms");

  // Frames from the description's links: the sensor's parent link with its list open.
  tabs->setCurrentIndex(2);
  shoot(&tab, "configuration_frames_from_links",
        [&]() { tab.findChild<QAction*>("sensorParentLinkEdit_links")->trigger(); });

  tabs->setCurrentIndex(1);
  QTest::mouseClick(child<QPushButton>(&tab, "printTargetButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return !tab.printableTarget()->targets().isEmpty(); }, 8000));
  shoot(&tab, "configuration_printable_target");

  tab.jointsPage()->removeSelectedTransform();
  tabs->setCurrentIndex(0);
  QTest::keyClicks(child<QLineEdit>(&tab, "worldLinkEdit"), "_x");
  QTest::mouseClick(child<QPushButton>(&tab, "updateButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return statusOf(&tab).contains("Saved"); }, 8000)) << statusOf(&tab);
  ASSERT_TRUE(waitFor([&]() { return !tab.nodeReload()->busy(); }, 8000));
  shoot(&tab, "configuration_reload_answers");
}
