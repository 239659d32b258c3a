// Qt-level tests of the Calibration tab (argument table built from `calibrate --describe-flags`,
// the run, progress and results) and of the panel shell, against test/panel/fake_calibrate; one
// contract test runs the real calibrate on the argument list the table builds.
#include <gtest/gtest.h>

#include <QAction>
#include <QComboBox>
#include <QDir>
#include <QDoubleSpinBox>
#include <QFile>
#include <QLabel>
#include <QLineEdit>
#include <QMenu>
#include <QPlainTextEdit>
#include <QProcess>
#include <QPushButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QToolButton>

#include <ros/ros.h>
#include <rviz/config.h>

#include <atom_rviz_calibration/OptimizationProgress.h>

#include "atom_rviz_calibration/calibration_panel.h"
#include "atom_rviz_calibration/common/tool_client.h"
#include "atom_rviz_calibration/tabs/calibration/argument_table.h"
#include "atom_rviz_calibration/tabs/calibration/calibration_tab.h"
#include "atom_rviz_calibration/tabs/calibration/flag_editors.h"
#include "atom_rviz_calibration/tabs/calibration/progress_charts.h"
#include "panel_fakes.h"
#include "panel_test_utils.h"

using namespace atom_rviz_calibration;
using namespace panel_test;

namespace
{
bool waitFlags(CalibrationTab& tab, int timeout_ms = 15000)
{
  return waitFor([&]() { return tab.flagsDone(); }, timeout_ms) && tab.flagsReady();
}

}  // namespace

TEST(CalibrationTab, TableIsBuiltFromTheFlagDescription)
{
  CalibrationTab tab;
  ASSERT_TRUE(waitFlags(tab)) << runStatus(tab).toStdString();
  EXPECT_EQ(runStatus(tab), "Idle.");
  const FlagSet& flags = tab.argumentTable()->flags();
  auto* table = child<QTableWidget>(&tab, "argsTable");
  int flag_rows = 0, group_rows = 0;
  for (int r = 0; r < table->rowCount(); ++r)
    (table->item(r, 0)->data(Qt::UserRole).toString().isEmpty() ? group_rows : flag_rows)++;
  EXPECT_EQ(flag_rows, flags.flags.size() - 1) << "every flag but the results file has a row";
  EXPECT_EQ(group_rows, flags.groups.size());
  EXPECT_EQ(flagItem(tab, kResultsFileDest), nullptr);
  for (const char* gone : { "ros_visualization", "show_images", "initial_pose_ghost", "phased_execution", "all_joints_fixed" })
    EXPECT_EQ(flagItem(tab, gone), nullptr) << gone;
  for (const char* added : { "lidar_residual", "f_scale", "max_iterations", "ground_truth", "pattern" })
    EXPECT_NE(flagItem(tab, added), nullptr) << added;

  QTableWidgetItem* json = flagItem(tab, kDatasetDest);
  ASSERT_NE(json, nullptr);
  EXPECT_EQ(json->text(), "-json  JSON file");
  EXPECT_EQ(flagItem(tab, "lidar_sigma")->text(), "-lidar_sigma  LiDAR sigma");
  EXPECT_FALSE(json->flags() & Qt::ItemIsUserCheckable) << "a required flag has no check box";
  EXPECT_TRUE(flagItem(tab, "verbose")->flags() & Qt::ItemIsUserCheckable);
  EXPECT_TRUE(flagItem(tab, "sample_residuals")->toolTip().contains("--sample_residuals"));

  // Editors from the value types: range, unit suffix, decimals, suggestion pre-filled.
  auto* sr = child<QDoubleSpinBox>(&tab, "arg_sample_residuals");
  EXPECT_DOUBLE_EQ(sr->value(), 0.5);
  EXPECT_GT(sr->minimum(), 0.0) << "the lower bound 0 is exclusive";
  auto* nig_t = child<QDoubleSpinBox>(&tab, "arg_noisy_initial_guess_0");
  auto* nig_r = child<QDoubleSpinBox>(&tab, "arg_noisy_initial_guess_1");
  EXPECT_EQ(nig_t->suffix(), " m");
  EXPECT_EQ(nig_r->suffix(), " rad");
  EXPECT_DOUBLE_EQ(nig_r->value(), 0.1745);
  EXPECT_GE(nig_r->decimals(), 4);
  EXPECT_EQ(child<QDoubleSpinBox>(&tab, "arg_f_scale")->suffix(), " sigma");
  auto* mi = child<QSpinBox>(&tab, "arg_max_iterations");
  EXPECT_EQ(mi->value(), 200);
  EXPECT_EQ(mi->minimum(), 1);
  auto* loss = child<QComboBox>(&tab, "arg_loss");
  ASSERT_EQ(loss->count(), 3);
  EXPECT_EQ(loss->currentText(), "huber");
  EXPECT_EQ(child<QComboBox>(&tab, "arg_lidar_residual")->currentText(), "plane");
  EXPECT_NE(child<QToolButton>(&tab, "arg_json_file_browse"), nullptr);
  EXPECT_NE(child<QToolButton>(&tab, "arg_output_xacro_browse"), nullptr);
  EXPECT_NE(child<QToolButton>(&tab, "arg_sensor_selection_function"), nullptr);
  EXPECT_NE(child<QLineEdit>(&tab, "arg_collection_selection_function"), nullptr);
  EXPECT_NE(child<QToolButton>(&tab, "arg_collection_selection_function_helper"), nullptr);
  EXPECT_NE(child<QLineEdit>(&tab, "arg_pattern"), nullptr);
  // Nothing is on, so only -json (empty: Calibrate waits for it) and -rf would be passed.
  EXPECT_TRUE(tab.arguments().isEmpty() || tab.arguments().first() == "-rf") << tab.arguments().join(' ').toStdString();
  EXPECT_FALSE(child<QPushButton>(&tab, "calibrateButton")->isEnabled());
  EXPECT_TRUE(child<QPushButton>(&tab, "calibrateButton")->toolTip().contains("-json"));
}

TEST(CalibrationTab, CommandLineBuildsFromTheTable)
{
  CalibrationTab tab;
  ASSERT_TRUE(waitFlags(tab));
  tab.setConfig(demoSummary());
  child<QLineEdit>(&tab, "arg_json_file")->setText("/data/fake/dataset.json");
  flagItem(tab, "verbose")->setCheckState(Qt::Checked);
  child<QDoubleSpinBox>(&tab, "arg_sample_residuals")->setValue(0.25);  // editing a value ticks its flag
  QTest::keyClicks(child<QLineEdit>(&tab, "arg_collection_selection_function"), "2-5 !3");
  for (QAction* a : child<QToolButton>(&tab, "arg_sensor_selection_function")->menu()->actions())
    if (a->text() == "world_camera" || a->text() == "lidar2d")
      a->setChecked(false);
  const QStringList args = tab.arguments();
  const QStringList expected{ "-json", "/data/fake/dataset.json", "-ssf", "hand_camera,lidar3d", "-csf", "2-5 !3",
                              "-sr", "0.25", "-v", "-rf", tab.resultsFile() };
  EXPECT_EQ(args, expected) << args.join(' ').toStdString();
  const QString shown = child<QPlainTextEdit>(&tab, "commandEdit")->toPlainText();
  EXPECT_TRUE(shown.startsWith("rosrun atom_rviz_calibration calibrate -json /data/fake/dataset.json "
                               "-ssf \"hand_camera,lidar3d\" -csf '2-5 !3' -sr 0.25 -v -rf "))
      << shown.toStdString();
  EXPECT_TRUE(child<QPushButton>(&tab, "calibrateButton")->isEnabled());
  // Help: every flag of the description, with its syntax.
  auto box = answerNextMessageBox(QMessageBox::Ok);
  QTest::mouseClick(child<QPushButton>(&tab, "helpButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return box->seen; }));
  EXPECT_EQ(box->text.count("<tt>"), tab.argumentTable()->flags().flags.size());
  EXPECT_TRUE(box->text.contains("-nig&nbsp;TRANSLATION ROTATION") || box->text.contains("-nig&nbsp;")) << box->text.toStdString();
  EXPECT_TRUE(box->text.contains("<b>Noise model</b>"));
}

TEST(CalibrationTab, DatasetFromCollectDataPrefillsJsonAndCollections)
{
  CalibrationTab tab;
  tab.setDataset({ "000", "001", "007" }, "/data/fake/dataset.json");  // before the flags arrive: kept
  ASSERT_TRUE(waitFlags(tab));
  auto* json = child<QLineEdit>(&tab, "arg_json_file");
  auto* csf = child<QLineEdit>(&tab, "arg_collection_selection_function");
  EXPECT_EQ(json->text(), "/data/fake/dataset.json");
  EXPECT_EQ(csf->text(), "0-7");
  EXPECT_TRUE(csf->toolTip().contains("3 collections")) << csf->toolTip().toStdString();
  EXPECT_FALSE(tab.arguments().contains("-csf")) << "pre-filling the selection does not turn it on";
  // The helper leaves a collection out (and that turns the flag on).
  QMenu* helper = child<QToolButton>(&tab, "arg_collection_selection_function_helper")->menu();
  QAction* leave_out = nullptr;
  for (QAction* a : helper->actions())
    if (a->menu())
      for (QAction* c : a->menu()->actions())
        if (c->text() == "collection 001")
          leave_out = c;
  ASSERT_NE(leave_out, nullptr);
  leave_out->trigger();
  EXPECT_EQ(csf->text(), "0-7 !1");
  const QStringList args = tab.arguments();
  ASSERT_TRUE(args.contains("-csf"));
  EXPECT_EQ(args[args.indexOf("-csf") + 1], "0-7 !1");
  // A path the user typed is not overwritten; text that is no selection is marked.
  json->setText("/mine.json");
  tab.setDataset({ "000" }, "/data/other/dataset.json");
  EXPECT_EQ(json->text(), "/mine.json");
  csf->setText("0-7; rm -rf");
  EXPECT_TRUE(csf->property("invalid").toBool());
  csf->setText("lambda name: int(name) > 5");
  EXPECT_FALSE(csf->property("invalid").toBool());
}

TEST(CalibrationTab, SettingsLoadedBeforeTheFlagsArriveAreAppliedAndSavedByDest)
{
  rviz::Config config;
  rviz::Config arguments = config.mapMakeChild("Arguments");
  rviz::Config json = arguments.mapMakeChild(kDatasetDest);
  json.mapSetValue("On", true);
  json.mapSetValue("Value", "/saved/dataset.json");
  rviz::Config seed = arguments.mapMakeChild("sample_seed");
  seed.mapSetValue("On", true);
  seed.mapSetValue("Value", "17");
  rviz::Config nig = arguments.mapMakeChild("noisy_initial_guess");
  nig.mapSetValue("On", true);
  rviz::Config values = nig.mapMakeChild("Values");
  values.listAppendNew().setValue("0.2");
  values.listAppendNew().setValue("0.05");
  rviz::Config gone = arguments.mapMakeChild("ros_visualization");  // a flag calibrate no longer has
  gone.mapSetValue("On", true);
  arguments.mapSetValue("an_old_plain_key", "-v -csf");  // an older layout: ignored
  config.mapSetValue("Result Tab", 2);

  CalibrationTab tab;
  tab.load(config);
  ASSERT_TRUE(waitFlags(tab));
  const QStringList args = tab.arguments();
  EXPECT_EQ(args.mid(0, 2), (QStringList{ "-json", "/saved/dataset.json" }));
  ASSERT_TRUE(args.contains("-ss"));
  EXPECT_EQ(args[args.indexOf("-ss") + 1], "17");
  ASSERT_TRUE(args.contains("-nig"));
  EXPECT_EQ(args.mid(args.indexOf("-nig") + 1, 2), (QStringList{ "0.2", "0.05" }));
  EXPECT_FALSE(args.contains("-rv"));
  EXPECT_EQ(child<QTabWidget>(&tab, "resultTabs")->currentIndex(), 2);

  rviz::Config saved;
  tab.save(saved);
  const rviz::Config out = saved.mapGetChild("Arguments");
  QString value;
  bool on = false;
  EXPECT_TRUE(out.mapGetChild("sample_seed").mapGetString("Value", &value));
  EXPECT_EQ(value, "17");
  EXPECT_TRUE(out.mapGetChild("sample_seed").mapGetBool("On", &on) && on);
  EXPECT_FALSE(out.mapGetChild("ros_visualization").isValid());
  EXPECT_EQ(out.mapGetChild("noisy_initial_guess").mapGetChild("Values").listLength(), 2);
}

TEST(CalibrationTab, UnreadableFlagDescriptionsSayWhyAndNothingCanRun)
{
  struct Case
  {
    const char* mode;
    const char* expect;
  };
  for (const Case& c : { Case{ "bad-json", "without a JSON answer" }, Case{ "missing-key", "no \"dest\" key" },
                         Case{ "crash", "ImportError" } })
  {
    qputenv("FAKE_CALIBRATE_FLAGS", c.mode);
    CalibrationTab tab;
    ASSERT_TRUE(waitFor([&]() { return tab.flagsDone(); }, 15000)) << c.mode;
    qunsetenv("FAKE_CALIBRATE_FLAGS");
    EXPECT_FALSE(tab.flagsReady()) << c.mode;
    const QString status = runStatus(tab);
    EXPECT_TRUE(status.contains("Could not read calibrate's flags")) << c.mode << ": " << status.toStdString();
    EXPECT_TRUE(status.contains(c.expect)) << c.mode << ": " << status.toStdString();
    EXPECT_FALSE(tab.findChild<QLabel*>("runStatusLabel")->styleSheet().isEmpty()) << "shown in red";
    EXPECT_FALSE(child<QPushButton>(&tab, "calibrateButton")->isEnabled()) << c.mode;
    EXPECT_TRUE(tab.arguments().isEmpty()) << c.mode;
    EXPECT_EQ(child<QTableWidget>(&tab, "argsTable")->rowCount(), 1) << "one placeholder row";
  }
  CalibrationTab missing;
  missing.setCalibrateCommand("/nonexistent/calibrate", {});
  ASSERT_TRUE(waitFor([&]() { return missing.flagsDone(); }, 15000));
  EXPECT_TRUE(runStatus(missing).contains("could not start /nonexistent/calibrate")) << runStatus(missing).toStdString();
}

TEST(CalibrationTab, RunPlotsProgressAndShowsResults)
{
  ros::NodeHandle nh;
  ros::Publisher progress = nh.advertise<OptimizationProgress>("/calibrate/progress", 10, true);
  CalibrationTab tab;
  tab.initializeRos();
  tab.setCalibrateCommand(QString::fromStdString(g_fake_calibrate), {});
  ASSERT_TRUE(waitFlags(tab));
  child<QLineEdit>(&tab, "arg_json_file")->setText("/data/fake/dataset.json");
  ASSERT_TRUE(waitFor([&]() { return progress.getNumSubscribers() > 0; }));

  for (uint32_t i = 0; i < 4; ++i)
  {
    OptimizationProgress m;
    m.iteration = i;
    m.total_error = 1000.0 / (1 + i * i);
    m.sensor_names = { "hand_camera", "lidar3d" };
    m.sensor_rms = { 5.0 / (1 + i), 0.05 / (1 + i) };
    m.sensor_units = { "px", "m" };
    m.status = i == 0 ? "starting" : "running";
    progress.publish(m);
    ros::WallDuration(0.02).sleep();
  }
  ASSERT_TRUE(waitFor([&]() { return tab.charts()->pointCount() == 4; })) << tab.charts()->pointCount();
  EXPECT_EQ(tab.charts()->sensorSeriesCount(), 2);

  QTest::mouseClick(child<QPushButton>(&tab, "calibrateButton"), Qt::LeftButton);
  EXPECT_TRUE(tab.running());
  EXPECT_FALSE(child<QPushButton>(&tab, "calibrateButton")->isEnabled());
  EXPECT_TRUE(child<QPushButton>(&tab, "stopButton")->isEnabled());
  ASSERT_TRUE(waitFor([&]() { return !tab.running(); }, 10000));
  EXPECT_TRUE(runStatus(tab).contains("finished")) << runStatus(tab).toStdString();
  EXPECT_TRUE(child<QPlainTextEdit>(&tab, "outputEdit")->toPlainText().contains("fake calibrate args: -json"));
  auto* results = child<QTableWidget>(&tab, "resultsTable");
  ASSERT_EQ(results->rowCount(), 2);
  EXPECT_EQ(results->item(0, 0)->text(), "hand_camera (rgb) · 1 rejected");
  EXPECT_EQ(results->item(0, 1)->text(), "0.583 / 0.412 px") << "per point / per coordinate";
  EXPECT_EQ(results->item(0, 2)->text(), "0.409 px (0.5)") << "estimated (configured) noise";
  EXPECT_EQ(results->item(0, 3)->text(), "0.31 / 0.012");
  EXPECT_EQ(results->item(1, 1)->text(), "10.20 mm");
  EXPECT_EQ(results->item(1, 2)->text(), "10.10 mm (10)");
  EXPECT_EQ(results->item(1, 4)->text(), "–");
  EXPECT_TRUE(child<QLabel>(&tab, "resultsVerdictLabel")->text().contains("converged"));
}

TEST(CalibrationTab, StopTerminatesTheRun)
{
  qputenv("FAKE_CALIBRATE_SLEEP", "30");
  CalibrationTab tab;
  tab.setCalibrateCommand(QString::fromStdString(g_fake_calibrate), {});
  ASSERT_TRUE(waitFlags(tab));
  child<QLineEdit>(&tab, "arg_json_file")->setText("/data/fake/dataset.json");
  QTest::mouseClick(child<QPushButton>(&tab, "calibrateButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return child<QPlainTextEdit>(&tab, "outputEdit")->toPlainText().contains("fake calibrate args"); }, 8000));
  QElapsedTimer clock;
  clock.start();
  QTest::mouseClick(child<QPushButton>(&tab, "stopButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return !tab.running(); }, 6000));
  EXPECT_LT(clock.elapsed(), 5000);
  EXPECT_TRUE(runStatus(tab).contains("Stopped"));
  EXPECT_TRUE(child<QLabel>(&tab, "resultsVerdictLabel")->text().contains("stopped"))
      << child<QLabel>(&tab, "resultsVerdictLabel")->text().toStdString();
  qunsetenv("FAKE_CALIBRATE_SLEEP");
}

// The contract with calibrate: the table is built from the REAL --describe-flags, every flag is
// turned on with its suggested (else default) value, and the real calibrate's parser must accept
// the argument list the tab would run. The dataset does not exist, so calibrate stops right
// after parsing, on that: any flag or value it refuses is reported before it gets there.
TEST(CalibrationTabRealCalibrate, ParserAcceptsEveryFlagTheTableBuilds)
{
  const QString calibrate = findPackageExecutable("atom_rviz_calibration", "calibrate");
  if (calibrate.isEmpty())
    GTEST_SKIP() << "calibrate not built";
  QTemporaryDir dir;
  ASSERT_TRUE(dir.isValid());
  CalibrationTab tab;
  tab.setCalibrateCommand(calibrate, {});
  ASSERT_TRUE(waitFlags(tab, 30000)) << runStatus(tab).toStdString();
  EXPECT_EQ(runStatus(tab), "Idle.") << "the panel only half understands calibrate's flags: " << runStatus(tab).toStdString();
  tab.setConfig(demoSummary());
  tab.setDataset({ "000", "001", "002" }, {});
  ArgumentTable* table = tab.argumentTable();
  const QString missing_dataset = dir.filePath("no_such_dataset.json");
  QFile existing(dir.filePath("ground_truth.json"));
  ASSERT_TRUE(existing.open(QIODevice::WriteOnly));
  existing.write("{}");
  existing.close();

  int valued = 0;
  for (const Flag& f : table->flags().flags)
  {
    if (f.dest == kResultsFileDest)
      continue;
    QStringList values;
    for (int i = 0; i < f.values.size(); ++i)
    {
      ValueEditor* editor = table->editor(f.dest, i);
      ASSERT_NE(editor, nullptr) << f.name.toStdString();
      const QString suggested = f.initialText(i);
      if (!suggested.isEmpty())
      {
        EXPECT_TRUE(editor->accepts(suggested)) << f.name.toStdString() << ": the editor cannot show " << suggested.toStdString();
        EXPECT_EQ(editor->text(), suggested) << f.name.toStdString();
      }
      QString v = editor->text();
      if (v.isEmpty() && f.values[i].type == "path")
        v = f.dest == kDatasetDest ? missing_dataset
                                   : f.values[i].path_mode == "save" ? dir.filePath(f.dest + ".out") : existing.fileName();
      else if (v.isEmpty())
        v = QStringLiteral("pattern_1");
      values << v;
      ++valued;
    }
    table->setState(f.dest, true, values);
  }
  ASSERT_GT(valued, 10);
  const QStringList args = tab.arguments();
  for (const Flag& f : table->flags().flags)
    EXPECT_TRUE(args.contains(f.name)) << f.name.toStdString() << " is not in " << args.join(' ').toStdString();

  QProcess p;
  p.setProcessChannelMode(QProcess::MergedChannels);
  p.start(calibrate, args);
  ASSERT_TRUE(p.waitForFinished(60000)) << "calibrate did not stop";
  const QString out = QString::fromUtf8(p.readAll());
  EXPECT_FALSE(out.contains("calibrate: -")) << "calibrate refused the panel's arguments:\n" << out.toStdString();
  EXPECT_FALSE(out.contains("usage:")) << out.toStdString();
  EXPECT_TRUE(out.contains("-json") && out.contains("does not exist")) << "calibrate stopped elsewhere:\n" << out.toStdString();
  EXPECT_EQ(p.exitCode(), 2) << out.toStdString();
}

// ================================================================== the panel shell

TEST(CalibrationPanel, SavesAndRestoresItsStateInTheRvizConfig)
{
  rviz::Config config;
  {
    CalibrationPanel panel;
    panel.onInitialize();
    QSignalSpy changed(&panel, &rviz::Panel::configChanged);
    panel.setCurrentTab(3);
    EXPECT_GE(changed.count(), 1);
    panel.findChild<QLineEdit*>("packageEdit")->setText("fake_calibration");
    ASSERT_TRUE(waitFlags(*panel.calibrationTab()));
    panel.calibrationTab()->findChild<QLineEdit*>("arg_json_file")->setText("/data/fake/dataset.json");
    panel.calibrationTab()->findChild<QSpinBox*>("arg_sample_seed")->setValue(17);
    panel.save(config);
  }
  CalibrationPanel restored;
  restored.onInitialize();
  restored.load(config);
  EXPECT_EQ(restored.currentTab(), 3);
  EXPECT_EQ(restored.findChild<QLineEdit*>("packageEdit")->text(), "fake_calibration");
  ASSERT_TRUE(waitFlags(*restored.calibrationTab()));
  const QStringList args = restored.calibrationTab()->arguments();
  EXPECT_EQ(args.mid(0, 4), (QStringList{ "-json", "/data/fake/dataset.json", "-ss", "17" }));
}
