// End to end through the panel: the real CalibrationPanel (its four tabs wired by the panel
// itself) on a real X display, driven only through its widgets, against the real demo back end
// (simulator, set_initial_estimate, collect_data; test/ros/e2e_panel_demo.test), through the
// four phases, ending with the calibrated URDF against the simulator's true robot (the accuracy bars).
//
// The phases are separate gtest cases that run in order on one panel; a failed phase makes the
// later ones fail (they need its result) with their own message.
#include <gtest/gtest.h>

#include <QApplication>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileDialog>
#include <QFileInfo>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QProcess>
#include <QPushButton>
#include <QTabWidget>
#include <QTableWidget>
#include <QTest>
#include <QTreeWidget>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <ros/package.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "../panel/panel_test_utils.h"
#include "atom_rviz_calibration/calibration_panel.h"
#include "atom_rviz_calibration/common/tool_client.h"
#include "atom_rviz_calibration/tabs/calibration/calibration_tab.h"
#include "atom_rviz_calibration/tabs/calibration/progress_charts.h"
#include "atom_rviz_calibration/tabs/collect_data/collect_data_tab.h"
#include "atom_rviz_calibration/tabs/collect_data/readiness_view.h"
#include "atom_rviz_calibration/tabs/configuration/configuration_tab.h"
#include "atom_rviz_calibration/tabs/initial_estimate/initial_estimate_tab.h"

using namespace atom_rviz_calibration;
using namespace panel_test;

namespace
{
struct Params
{
  std::string config;            // the demo config.yml (what phase 1 loads)
  std::string nominal_urdf;      // the demo's nominal description
  std::string dataset_dir;       // collect_data's ~output
  std::string initial_estimate;  // set_initial_estimate's ~output
  std::string ground_truth;      // the simulator's ground_truth_file (true.urdf next to it)
  std::string results_dir;       // screenshots, stall, accuracy
  std::string compare_script;    // test/e2e/compare_urdfs.py
  std::string work_dir;          // the back end's folder (removed when every test passed)
  int collections = 20;
};
Params g;
CalibrationPanel* g_panel = nullptr;
int g_kept_collections = 0;

template <class T>
T* child(QWidget* w, const char* name)
{
  T* c = w ? w->findChild<T*>(name) : nullptr;
  EXPECT_NE(c, nullptr) << "no widget " << name;
  return c;
}

std::string text(QWidget* tab, const char* label)
{
  auto* l = tab->findChild<QLabel*>(label);
  return l ? l->text().toStdString() : std::string("(no label ") + label + ")";
}

void screenshot(const std::string& name)
{
  QDir().mkpath(QString::fromStdString(g.results_dir));
  pump(300);  // let charts and tables repaint
  const QString file = QDir(QString::fromStdString(g.results_dir)).filePath(QString::fromStdString(name) + ".png");
  EXPECT_TRUE(g_panel->grab().save(file)) << "could not write " << file.toStdString();
  std::printf("[e2e] screenshot %s\n", file.toStdString().c_str());
}

void writeResult(const std::string& file, const std::string& content)
{
  QDir().mkpath(QString::fromStdString(g.results_dir));
  std::ofstream(g.results_dir + "/" + file) << content;
}

/** Tells when /joint_states has stood still for a while (the simulator's stops), like
 *  nodes/demo_runner.py's StillnessWatch. Callbacks on the global queue (the AsyncSpinner). */
class StillnessWatch
{
public:
  StillnessWatch()
  {
    sub_ = ros::NodeHandle().subscribe<sensor_msgs::JointState>("/joint_states", 10, [this](const sensor_msgs::JointStateConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto now = std::chrono::steady_clock::now();
      bool moved = last_.size() != m->position.size() || !have_;
      for (size_t i = 0; !moved && i < last_.size(); ++i)
        moved = std::abs(m->position[i] - last_[i]) > 1e-4;
      if (moved)
      {
        last_ = m->position;
        since_ = now;
        have_ = true;
      }
    });
  }
  double stillFor()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!have_)
      return 0.0;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since_).count();
  }

private:
  ros::Subscriber sub_;
  std::mutex mutex_;
  std::vector<double> last_;
  std::chrono::steady_clock::time_point since_;
  bool have_ = false;
};

/** Run compare_urdfs.py: sensor -> {joint, modality, translation_mm, rotation_deg}. */
QJsonObject compareUrdfs(const std::string& estimated, const std::string& reference)
{
  QProcess p;
  const QString python = QFile::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  p.start(python, { QString::fromStdString(g.compare_script), QString::fromStdString(g.config),
                    QString::fromStdString(estimated), QString::fromStdString(reference) });
  if (!p.waitForFinished(60000))
  {
    p.kill();
    return QJsonObject{ { "error", "compare_urdfs.py did not finish within 60 s" } };
  }
  const QByteArray out = p.readAllStandardOutput();
  const QJsonDocument doc = QJsonDocument::fromJson(out);
  if (!doc.isObject())
    return QJsonObject{ { "error", "compare_urdfs.py printed no JSON: " + QString::fromUtf8(out + p.readAllStandardError()) } };
  return doc.object();
}

bool fileExists(const std::string& path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0;
}

int treeCount(CollectDataTab* tab)
{
  return tab->findChild<QTreeWidget*>("collectionsTree")->topLevelItemCount();
}

}  // namespace

// ================================================================== 1. Configuration

TEST(E2EPanelDemo, Phase1_ConfigurationLoadsTheDemoConfig)
{
  ConfigurationTab* tab = g_panel->configurationTab();
  g_panel->setCurrentTab(0);
  // The ROS package route when the package has calibration/config.yml, else (or with
  // ATOM_E2E_BROWSE=1) Browse… (the file dialog, answered by typing the path into it).
  const std::string pkg = ros::package::getPath("atom_rviz_calibration");
  const bool by_package = !pkg.empty() && fileExists(pkg + "/calibration/config.yml") && !std::getenv("ATOM_E2E_BROWSE");
  if (by_package)
  {
    g.config = pkg + "/calibration/config.yml";
    auto* package = child<QLineEdit>(tab, "packageEdit");
    package->clear();
    QTest::keyClicks(package, "atom_rviz_calibration");
    QTest::mouseClick(child<QPushButton>(tab, "loadButton"), Qt::LeftButton);
  }
  else
  {
    auto dialog_seen = std::make_shared<bool>(false);
    auto* timer = new QTimer;
    QObject::connect(timer, &QTimer::timeout, [timer, dialog_seen]() {
      auto* dlg = qobject_cast<QFileDialog*>(QApplication::activeModalWidget());
      if (!dlg)
        return;
      *dialog_seen = true;
      timer->stop();
      timer->deleteLater();
      auto* name = dlg->findChild<QLineEdit*>("fileNameEdit");
      if (name)
      {
        name->clear();
        QTest::keyClicks(name, QString::fromStdString(g.config));
      }
      else
        dlg->selectFile(QString::fromStdString(g.config));
      static_cast<QDialog*>(dlg)->accept();  // QFileDialog::accept(), as the Open button does
    });
    timer->start(20);
    QTest::mouseClick(child<QPushButton>(tab, "browseButton"), Qt::LeftButton);
    ASSERT_TRUE(waitFor([&]() { return *dialog_seen; }, 5000)) << "Browse… opened no file dialog";
  }
  std::printf("[e2e] phase 1: loading %s via %s\n", g.config.c_str(), by_package ? "the ROS package field" : "Browse…");
  ASSERT_TRUE(waitFor([&]() { return !tab->configPath().isEmpty() && !tab->configTool()->busy(); }, 20000))
      << text(tab, "statusLabel");
  EXPECT_EQ(QFileInfo(tab->configPath()).canonicalFilePath(), QFileInfo(QString::fromStdString(g.config)).canonicalFilePath());
  EXPECT_TRUE(tab->problems().isEmpty()) << text(tab, "statusLabel");

  // The fields show the config (demo/calibration/config.yml).
  EXPECT_EQ(child<QLineEdit>(tab, "worldLinkEdit")->text(), "world");
  EXPECT_EQ(child<QLineEdit>(tab, "maxDurationEdit")->text(), "0.5");
  EXPECT_EQ(child<QLineEdit>(tab, "dimensionXEdit")->text(), "11");
  EXPECT_EQ(child<QLineEdit>(tab, "dimensionYEdit")->text(), "8");
  EXPECT_EQ(child<QLineEdit>(tab, "sizeEdit")->text(), "0.06");
  EXPECT_EQ(child<QComboBox>(tab, "patternTypeCombo")->currentText(), "charuco");
  auto* sensors = child<QComboBox>(tab, "sensorCombo");
  QStringList names;
  for (int i = 0; i < sensors->count(); ++i)
    names << sensors->itemText(i);
  names.sort();
  EXPECT_EQ(names, (QStringList{ "hand_camera", "lidar2d", "lidar3d", "rgbd_depth", "rgbd_rgb", "world_camera" }))
      << names.join(',').toStdString();
  sensors->setCurrentText("lidar3d");
  EXPECT_EQ(child<QLineEdit>(tab, "topicNameEdit")->text(), "/lidar3d/points");
  EXPECT_EQ(child<QLineEdit>(tab, "sensorParentLinkEdit")->text(), "tripod_top");
  EXPECT_EQ(child<QComboBox>(tab, "modalityCombo")->currentText(), "lidar3d");
  screenshot("phase_1_configuration");
  auto* sub_tabs = child<QTabWidget>(tab, "subTabs");
  sub_tabs->setCurrentWidget(child<QWidget>(tab, "sensorsPage"));
  screenshot("phase_1_configuration_sensors");
  sub_tabs->setCurrentIndex(0);
}

// ================================================================== 2. Initial Estimate

TEST(E2EPanelDemo, Phase2_InitialEstimateNudgeMovesTheTfAndSaveWritesTheUrdf)
{
  InitialEstimateTab* tab = g_panel->initialEstimateTab();
  g_panel->setCurrentTab(1);
  ASSERT_TRUE(waitFor([&]() { return tab->backend()->available(); }, 60000)) << text(tab, "statusLabel");
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);

  // Select lidar2d (base_link -> lidar2d_link, xyz 0.32 0 0.4 rpy 0 0 0) by clicking its row.
  auto* table = child<QTableWidget>(tab, "sensorsTable");
  QTableWidgetItem* item = nullptr;
  for (int r = 0; r < table->rowCount(); ++r)
    if (table->item(r, 0) && table->item(r, 0)->data(Qt::UserRole).toString() == "lidar2d")
      item = table->item(r, 0);
  ASSERT_NE(item, nullptr) << "lidar2d is not in the sensors table";
  table->scrollToItem(item);
  QTest::mouseClick(table->viewport(), Qt::LeftButton, {}, table->visualItemRect(item).center());
  ASSERT_EQ(tab->selectedSensor(), "lidar2d");
  EXPECT_TRUE(child<QLabel>(tab, "selectedSensorLabel")->text().contains("lidar2d"));
  auto* pose_group = child<QWidget>(tab, "poseGroup");
  ASSERT_TRUE(waitFor([&]() { return pose_group->isEnabled(); }, 20000)) << "the lidar2d marker pose never arrived";

  auto lookup = [&](geometry_msgs::TransformStamped& out) {
    try
    {
      out = buffer.lookupTransform("base_link", "lidar2d_link", ros::Time(0));
      return true;
    }
    catch (const tf2::TransformException&)
    {
      return false;
    }
  };
  geometry_msgs::TransformStamped before, now;
  ASSERT_TRUE(waitFor([&]() { return lookup(before); }, 15000)) << "no TF base_link -> lidar2d_link";
  auto* x = child<QDoubleSpinBox>(tab, "xSpin");
  EXPECT_NEAR(x->value(), before.transform.translation.x, 1e-3) << "the spin box does not show the marker's pose";
  const double x0 = x->value();

  // Nudge: +50 mm in x through the spin box; the TF follows by exactly that, nothing else moves.
  x->setFocus();
  x->setValue(x0 + 0.050);
  const bool moved = waitFor(
      [&]() { return lookup(now) && std::abs(now.transform.translation.x - (before.transform.translation.x + 0.050)) < 1e-4; }, 5000);
  EXPECT_TRUE(moved) << "TF x " << now.transform.translation.x << ", wanted " << before.transform.translation.x + 0.050;
  EXPECT_NEAR(now.transform.translation.y, before.transform.translation.y, 1e-6);
  EXPECT_NEAR(now.transform.translation.z, before.transform.translation.z, 1e-6);
  EXPECT_NEAR(std::abs(now.transform.rotation.w * before.transform.rotation.w + now.transform.rotation.x * before.transform.rotation.x +
                       now.transform.rotation.y * before.transform.rotation.y + now.transform.rotation.z * before.transform.rotation.z),
              1.0, 1e-6);
  screenshot("phase_2_initial_estimate");

  // Put it back with the spin box, then Save Pose.
  x->setValue(x0);
  EXPECT_TRUE(waitFor([&]() { return lookup(now) && std::abs(now.transform.translation.x - before.transform.translation.x) < 1e-6; }, 5000))
      << "TF x " << now.transform.translation.x << " after putting it back, wanted " << before.transform.translation.x;
  // Save Pose calls set_initial_estimate's save_poses service; its answer is the status line.
  auto* save = child<QPushButton>(tab, "savePoseButton");
  ASSERT_TRUE(save->isEnabled());
  QTest::mouseClick(save, Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return save->isEnabled() && fileExists(g.initial_estimate); }, 15000))
      << "no initial-estimate URDF at " << g.initial_estimate << "; status: " << text(tab, "statusLabel");
  EXPECT_NE(text(tab, "statusLabel").find("set_initial_estimate: "), std::string::npos) << text(tab, "statusLabel");
  EXPECT_TRUE(child<QLabel>(tab, "statusLabel")->styleSheet().isEmpty()) << "Save Pose failed: " << text(tab, "statusLabel");
  // The saved URDF has lidar2d back at its nominal pose (the nudge was undone).
  const QJsonObject diff = compareUrdfs(g.initial_estimate, g.nominal_urdf);
  ASSERT_FALSE(diff.contains("error")) << diff.value("error").toString().toStdString();
  EXPECT_LT(diff.value("lidar2d").toObject().value("translation_mm").toDouble(), 1e-3);
  EXPECT_LT(diff.value("lidar2d").toObject().value("rotation_deg").toDouble(), 1e-4);
  std::printf("[e2e] phase 2: nudged lidar2d by +50 mm in x (TF followed), put back, saved %s\n", g.initial_estimate.c_str());
}

// ================================================================== 3. Collect Data

TEST(E2EPanelDemo, Phase3_CollectDataSavesAtEveryStopAndDeletesOne)
{
  CollectDataTab* tab = g_panel->collectDataTab();
  g_panel->setCurrentTab(2);
  ASSERT_TRUE(waitFor([&]() { return tab->backend()->available(); }, 60000)) << text(tab, "statusLabel");
  auto* save = child<QPushButton>(tab, "saveButton");
  auto* tree = child<QTreeWidget>(tab, "collectionsTree");
  // collect_data's readiness: a light per sensor of the config.
  ASSERT_TRUE(waitFor([&]() { return tab->readiness()->received(); }, 20000)) << text(tab, "readinessSummaryLabel");
  for (const char* sensor : { "hand_camera", "world_camera", "lidar3d", "lidar2d", "rgbd_rgb", "rgbd_depth" })
    EXPECT_NE(tab->findChild<QLabel*>(QStringLiteral("light_%1").arg(sensor)), nullptr) << "no light for " << sensor;
  StillnessWatch watch;
  const int wanted = g.collections + 1;  // one more: phase 3 deletes one
  std::vector<qint64> stalls, round_trips;
  int failures = 0;
  bool armed = true;
  QElapsedTimer clock;
  clock.start();
  const qint64 deadline_ms = 60000 + wanted * 12000;
  while (treeCount(tab) < wanted && clock.elapsed() < deadline_ms)
  {
    if (!(armed && watch.stillFor() >= 1.0 && save->isEnabled()))
    {
      if (!armed && watch.stillFor() < 0.3)
        armed = true;
      pump(20);
      continue;
    }
    armed = false;
    const int had = treeCount(tab);
    Heartbeat heartbeat;
    heartbeat.start();
    QElapsedTimer round_trip;
    round_trip.start();
    QTest::mouseClick(save, Qt::LeftButton);
    // Done: the tree grew (save + refresh), or the status says the save failed.
    waitFor([&]() { return treeCount(tab) > had || (save->isEnabled() && text(tab, "statusLabel").find("ailed") != std::string::npos); },
            15000);
    round_trips.push_back(round_trip.elapsed());
    stalls.push_back(heartbeat.stop());
    if (treeCount(tab) > had)
      std::printf("[e2e]   [%2d/%d] %s (%lld ms, GUI stall %lld ms)\n", treeCount(tab), wanted, text(tab, "statusLabel").c_str(),
                  static_cast<long long>(round_trips.back()), static_cast<long long>(stalls.back()));
    else
    {
      ++failures;
      std::printf("[e2e]   save did not add a collection: %s\n", text(tab, "statusLabel").c_str());
    }
  }
  ASSERT_GE(treeCount(tab), wanted) << "only " << treeCount(tab) << " collections after " << clock.elapsed() / 1000
                                    << " s; status: " << text(tab, "statusLabel");
  EXPECT_EQ(child<QLabel>(tab, "countLabel")->text(), QStringLiteral("Collections: %1").arg(treeCount(tab)));
  // Every collection has a row per sensor, and the cameras saw the board in most of them.
  int camera_detections = 0;
  for (int i = 0; i < tree->topLevelItemCount(); ++i)
  {
    QTreeWidgetItem* c = tree->topLevelItem(i);
    EXPECT_EQ(c->childCount(), 6) << c->text(0).toStdString();
    for (int k = 0; k < c->childCount(); ++k)
      if (c->child(k)->text(0).endsWith("camera") &&
          (c->child(k)->text(1).contains("yes") || c->child(k)->text(1).contains("partial")))
        ++camera_detections;
  }
  EXPECT_GE(camera_detections, treeCount(tab));

  // GUI-thread stall during Save Collection with the real back end.
  std::vector<qint64> sorted = stalls;
  std::sort(sorted.begin(), sorted.end());
  const qint64 max_stall = sorted.empty() ? 0 : sorted.back();
  const qint64 median_stall = sorted.empty() ? 0 : sorted[sorted.size() / 2];
  std::vector<qint64> rt = round_trips;
  std::sort(rt.begin(), rt.end());
  std::ostringstream table;
  table << "GUI-thread stall during Save Collection (5 ms heartbeat, real demo back end, " << stalls.size() << " saves):\n"
        << "  max gap " << max_stall << " ms, median gap " << median_stall << " ms\n"
        << "  round trip click -> tree updated: median " << (rt.empty() ? 0 : rt[rt.size() / 2]) << " ms, max "
        << (rt.empty() ? 0 : rt.back()) << " ms\n"
        << "  saves that added no collection: " << failures << "\n";
  std::printf("[e2e] %s", table.str().c_str());
  writeResult("e2e_panel_stall.txt", table.str());
  EXPECT_LT(max_stall, 250) << table.str();

  // Delete one: select collection 001's row, click Delete, the confirmation is answered Yes.
  const int before = treeCount(tab);
  QTreeWidgetItem* victim = tree->topLevelItem(1);
  const QString victim_name = victim->data(0, Qt::UserRole).toString();
  tree->scrollToItem(victim);
  QTest::mouseClick(tree->viewport(), Qt::LeftButton, {}, tree->visualItemRect(victim).center());
  ASSERT_EQ(tab->selectedCollection(), victim_name);
  ASSERT_TRUE(waitFor([&]() { return child<QPushButton>(tab, "deleteButton")->isEnabled(); }));
  auto yes = answerNextMessageBox(QMessageBox::Yes);
  QTest::mouseClick(child<QPushButton>(tab, "deleteButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return yes->seen; }, 5000)) << "no confirmation dialog";
  EXPECT_TRUE(yes->text.contains(victim_name)) << yes->text.toStdString();
  ASSERT_TRUE(waitFor([&]() { return treeCount(tab) == before - 1; }, 15000)) << text(tab, "statusLabel");
  for (int i = 0; i < tree->topLevelItemCount(); ++i)
    EXPECT_NE(tree->topLevelItem(i)->data(0, Qt::UserRole).toString(), victim_name);
  EXPECT_EQ(child<QLabel>(tab, "countLabel")->text(), QStringLiteral("Collections: %1").arg(before - 1));
  g_kept_collections = treeCount(tab);
  EXPECT_GE(g_kept_collections, g.collections);
  tree->topLevelItem(tree->topLevelItemCount() - 1)->setExpanded(true);
  tree->scrollToBottom();
  screenshot("phase_3_collect_data");
  std::printf("[e2e] phase 3: %d collections kept (deleted %s) in %.0f s\n", g_kept_collections, victim_name.toStdString().c_str(),
              clock.elapsed() / 1000.0);
}

// ================================================================== 4. Calibration

TEST(E2EPanelDemo, Phase4_CalibrationMeetsTheAccuracyBars)
{
  ASSERT_GE(g_kept_collections, g.collections) << "phase 3 did not collect enough";
  CalibrationTab* tab = g_panel->calibrationTab();
  g_panel->setCurrentTab(3);
  ASSERT_TRUE(waitFor([&]() { return tab->flagsDone(); }, 30000));
  ASSERT_TRUE(tab->flagsReady()) << text(tab, "runStatusLabel");
  auto* json = child<QLineEdit>(tab, "arg_json_file");
  const QString dataset = QDir(QString::fromStdString(g.dataset_dir)).filePath("dataset.json");
  // Pre-filled from the Collect Data tab (get_dataset's _metadata.dataset_file).
  ASSERT_TRUE(waitFor([&]() { return !json->text().isEmpty(); }, 5000)) << "-json was not pre-filled from the dataset";
  EXPECT_EQ(QFileInfo(json->text()).canonicalFilePath(), QFileInfo(dataset).canonicalFilePath());

  const std::string calibrated = g.results_dir + "/e2e_calibrated.urdf";
  std::remove(calibrated.c_str());
  auto* ox = child<QLineEdit>(tab, "arg_output_xacro");
  // -ox is on by default, beside the dataset, named after the description.
  EXPECT_EQ(QFileInfo(ox->text()).absolutePath(), QFileInfo(dataset).absolutePath()) << ox->text().toStdString();
  EXPECT_TRUE(ox->text().endsWith("demo_robot_calibrated.urdf")) << ox->text().toStdString();
  ox->clear();
  QTest::keyClicks(ox, QString::fromStdString(calibrated));
  EXPECT_TRUE(tab->arguments().contains("-ox")) << tab->arguments().join(' ').toStdString();
  std::printf("[e2e] phase 4: %s\n", tab->commandLine().toStdString().c_str());

  auto* calibrate = child<QPushButton>(tab, "calibrateButton");
  ASSERT_TRUE(calibrate->isEnabled());
  QTest::mouseClick(calibrate, Qt::LeftButton);
  ASSERT_TRUE(tab->running()) << text(tab, "runStatusLabel");
  QElapsedTimer clock;
  clock.start();
  int max_points = 0;
  const bool done = waitFor(
      [&]() {
        max_points = std::max(max_points, tab->charts()->pointCount());
        return !tab->running();
      },
      240000);
  const std::string output = child<QPlainTextEdit>(tab, "outputEdit")->toPlainText().toStdString();
  ASSERT_TRUE(done) << "calibrate still running after 240 s";
  std::printf("[e2e] calibrate took %.1f s: %s\n", clock.elapsed() / 1000.0, text(tab, "runStatusLabel").c_str());
  EXPECT_NE(text(tab, "runStatusLabel").find("finished"), std::string::npos)
      << text(tab, "runStatusLabel") << "\n--- output ---\n"
      << output.substr(output.size() > 4000 ? output.size() - 4000 : 0);
  const std::string verdict = text(tab, "resultsVerdictLabel");
  EXPECT_NE(verdict.find("<b>converged</b>"), std::string::npos) << verdict << "\n" << text(tab, "resultsSummaryLabel");
  EXPECT_NE(text(tab, "resultsSummaryLabel").find("Calibrated description written to"), std::string::npos)
      << text(tab, "resultsSummaryLabel");
  auto* results = child<QTableWidget>(tab, "resultsTable");
  EXPECT_EQ(results->rowCount(), 6);  // the demo's six sensors
  // The ground truth beside the dataset was found (-gt): the Error column is filled.
  EXPECT_TRUE(tab->arguments().contains("-gt")) << tab->arguments().join(' ').toStdString();
  for (int r = 0; r < results->rowCount(); ++r)
    EXPECT_NE(results->item(r, 4)->text(), "–") << results->item(r, 0)->text().toStdString();
  // The live plots got the progress of this run.
  EXPECT_GT(tab->charts()->pointCount(), 0) << "no progress point in the total-error chart";
  // … from the start: one point per iteration (0 … n), none lost to a late subscription.
  QFile results_file(tab->resultsFile());
  ASSERT_TRUE(results_file.open(QIODevice::ReadOnly)) << "no -rf results file " << tab->resultsFile().toStdString();
  const int iterations = QJsonDocument::fromJson(results_file.readAll()).object().value("iterations").toInt(-1);
  EXPECT_GE(tab->charts()->pointCount(), iterations + 1) << iterations << " iterations";
  EXPECT_EQ(tab->charts()->sensorSeriesCount(), 6);
  std::printf("[e2e] live plots: %d points for %d iterations, %d per-sensor series\n", tab->charts()->pointCount(), iterations,
              tab->charts()->sensorSeriesCount());
  screenshot("phase_4_calibration");
  auto* result_tabs = child<QTabWidget>(tab, "resultTabs");
  result_tabs->setCurrentWidget(child<QWidget>(tab, "progressPage"));
  screenshot("phase_4_calibration_progress");
  result_tabs->setCurrentWidget(child<QWidget>(tab, "resultsPage"));

  // The calibrated URDF against the simulator's true robot.
  ASSERT_TRUE(fileExists(calibrated)) << "calibrate wrote no -ox file " << calibrated;
  const std::string true_urdf = QFileInfo(QString::fromStdString(g.ground_truth)).absoluteDir().filePath("true.urdf").toStdString();
  ASSERT_TRUE(fileExists(true_urdf)) << "the simulator wrote no " << true_urdf;
  const QJsonObject errors = compareUrdfs(calibrated, true_urdf);
  ASSERT_FALSE(errors.contains("error")) << errors.value("error").toString().toStdString();
  ASSERT_EQ(errors.size(), 6);  // the four sensors and the RGB-D camera's colour and depth
  std::ostringstream report;
  report << "calibrated (panel, " << g_kept_collections << " collections) vs true robot, accuracy bars:\n";
  char line[200];
  std::snprintf(line, sizeof(line), "  %-13s %-18s %-8s %9s %9s %12s\n", "sensor", "joint", "modality", "err t mm", "err r deg", "bar");
  report << line;
  for (auto it = errors.begin(); it != errors.end(); ++it)
  {
    const QJsonObject e = it.value().toObject();
    const bool camera = e.value("modality").toString() == "rgb";
    const double bar_t = camera ? 2.0 : 5.0, bar_r = camera ? 0.1 : 0.2;
    const double t = e.value("translation_mm").toDouble(), r = e.value("rotation_deg").toDouble();
    std::snprintf(line, sizeof(line), "  %-13s %-18s %-8s %9.3f %9.4f %5.0f / %4.2f %s\n", it.key().toStdString().c_str(),
                  e.value("joint").toString().toStdString().c_str(), e.value("modality").toString().toStdString().c_str(), t, r,
                  bar_t, bar_r, (t < bar_t && r < bar_r) ? "ok" : "FAIL");
    report << line;
    EXPECT_LT(t, bar_t) << it.key().toStdString() << " translation error (mm)";
    EXPECT_LT(r, bar_r) << it.key().toStdString() << " rotation error (deg)";
  }
  std::printf("[e2e] %s", report.str().c_str());
  writeResult("e2e_panel_accuracy.txt", report.str());
}

// ================================================================== main

namespace
{
pid_t g_xvfb = 0;

/** A display for the panel: $DISPLAY, else an Xvfb of our own (killed at exit). */
bool ensureDisplay()
{
  const char* d = std::getenv("DISPLAY");
  if (d && *d)
    return true;
  for (int n = 140; n < 200; ++n)
  {
    const std::string sock = "/tmp/.X11-unix/X" + std::to_string(n), lock = "/tmp/.X" + std::to_string(n) + "-lock";
    if (::access(sock.c_str(), F_OK) == 0 || ::access(lock.c_str(), F_OK) == 0)
      continue;
    const std::string display = ":" + std::to_string(n);
    const pid_t pid = ::fork();
    if (pid == 0)
    {
      ::execlp("Xvfb", "Xvfb", display.c_str(), "-screen", "0", "1280x800x24", "-nolisten", "tcp", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    if (pid < 0)
      break;
    for (int i = 0; i < 100; ++i)
    {
      int st = 0;
      if (::waitpid(pid, &st, WNOHANG) == pid)
      {
        std::fprintf(stderr, "[e2e] Xvfb %s exited at once (%s)\n", display.c_str(),
                     WIFEXITED(st) && WEXITSTATUS(st) == 127 ? "Xvfb is not installed" : "see its output above");
        return false;
      }
      if (::access(sock.c_str(), F_OK) == 0)
      {
        g_xvfb = pid;
        ::setenv("DISPLAY", display.c_str(), 1);
        std::printf("[e2e] DISPLAY was not set: started Xvfb on %s\n", display.c_str());
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ::kill(pid, SIGTERM);
    ::waitpid(pid, nullptr, 0);
  }
  return false;
}
}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "e2e_panel_demo_test");
  if (!ensureDisplay())
  {
    std::fprintf(stderr,
                 "[e2e] FAILED: no X display. This test drives the real panel on an X server: set DISPLAY "
                 "(tools/test.sh starts Xvfb) or install Xvfb (the test starts one when DISPLAY is unset).\n");
    return 1;
  }
  qunsetenv("QT_QPA_PLATFORM");  // a real X display, not offscreen
  ros::NodeHandle pnh("~");
  pnh.getParam("config", g.config);
  pnh.getParam("nominal_urdf", g.nominal_urdf);
  pnh.getParam("dataset_dir", g.dataset_dir);
  pnh.getParam("initial_estimate", g.initial_estimate);
  pnh.getParam("ground_truth_file", g.ground_truth);
  pnh.getParam("compare_script", g.compare_script);
  pnh.getParam("collections", g.collections);
  pnh.getParam("work_dir", g.work_dir);
  if (!pnh.getParam("results_dir", g.results_dir))
  {
    const char* results = std::getenv("ATOM_TEST_RESULTS");
    const char* ros_home = std::getenv("ROS_HOME");
    const char* home = std::getenv("HOME");
    g.results_dir = results ? std::string(results) :
                              std::string(ros_home ? ros_home : (std::string(home ? home : "/tmp") + "/.ros")) +
                                  "/test_results/atom_rviz_calibration";
  }
  QApplication app(argc, argv);
  ros::AsyncSpinner spinner(2);  // the test's own subscribers (the tabs pump their own queues)
  spinner.start();
  int rc = 1;
  {
    CalibrationPanel panel;
    g_panel = &panel;
    panel.onInitialize();
    panel.resize(560, 900);
    panel.setWindowTitle("ATOM Calibration (e2e test)");
    panel.show();
    if (!QTest::qWaitForWindowExposed(&panel, 5000))
      std::fprintf(stderr, "[e2e] the panel window was not exposed within 5 s\n");
    rc = RUN_ALL_TESTS();
    g_panel = nullptr;
  }
  spinner.stop();
  ros::shutdown();
  if (rc == 0 && g.work_dir.rfind("/tmp/", 0) == 0 && !std::getenv("ATOM_E2E_KEEP"))
    QDir(QString::fromStdString(g.work_dir)).removeRecursively();
  else if (!g.work_dir.empty())
    std::printf("[e2e] the back end's files are kept in %s\n", g.work_dir.c_str());
  if (g_xvfb > 0)
  {
    ::kill(g_xvfb, SIGTERM);
    ::waitpid(g_xvfb, nullptr, 0);
  }
  return rc;
}
