// Qt-level tests of the Calibration tab's results: the verdict of each kind of run (fake results
// files from test/panel/fake_calibrate), the rejected detections and dropped collections, the
// calibrated description written only by a converged run, -gt / -ox suggested from the dataset,
// the results kept for the next session, and the per-sensor chart's axis and legend.
#include <gtest/gtest.h>

#include <QApplication>
#include <QDialog>
#include <QFile>
#include <QFileDialog>
#include <QLabel>
#include <QLineEdit>
#include <QListWidget>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSpinBox>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QToolButton>
#include <QtCharts/QLogValueAxis>

#include <rviz/config.h>

#include "atom_rviz_calibration/tabs/calibration/argument_table.h"
#include "atom_rviz_calibration/tabs/calibration/calibration_tab.h"
#include "atom_rviz_calibration/tabs/calibration/progress_charts.h"
#include "panel_fakes.h"
#include "panel_test_utils.h"

using namespace atom_rviz_calibration;
using namespace panel_test;

namespace
{
void write(const QString& path, const QByteArray& text)
{
  QFile f(path);
  ASSERT_TRUE(f.open(QIODevice::WriteOnly));
  f.write(text);
}

QStringList issues(CalibrationTab& tab)
{
  QStringList out;
  auto* list = tab.findChild<QListWidget*>("resultsIssuesList");
  for (int i = 0; i < list->count(); ++i)
    out << list->item(i)->text();
  return out;
}

/** A Calibration tab on the fake calibrate, with a dataset in @p dir and the demo description. */
class ResultsTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ASSERT_TRUE(dir_.isValid());
    dataset_ = dir_.filePath("dataset.json");
    write(dataset_, "{}");
    target_ = dir_.filePath("demo_robot_calibrated.urdf");
    tab_.setCalibrateCommand(QString::fromStdString(g_fake_calibrate), {});
    ASSERT_TRUE(waitFor([&]() { return tab_.flagsDone(); }, 15000) && tab_.flagsReady());
    ConfigSummary summary = demoSummary();
    summary.description_path = "/opt/robot/urdf/demo_robot.urdf";
    tab_.setConfig(summary);
    tab_.setDataset({ "000", "001" }, dataset_);
  }
  void TearDown() override
  {
    qunsetenv("FAKE_CALIBRATE_VERDICT");
    qunsetenv("FAKE_CALIBRATE_SLEEP");
  }
  void run(const char* verdict, bool stop = false)
  {
    qputenv("FAKE_CALIBRATE_VERDICT", verdict);
    if (stop)
      qputenv("FAKE_CALIBRATE_SLEEP", "30");
    QTest::mouseClick(child<QPushButton>(&tab_, "calibrateButton"), Qt::LeftButton);
    ASSERT_TRUE(tab_.running());
    if (stop)
    {
      ASSERT_TRUE(waitFor([&]() { return child<QPlainTextEdit>(&tab_, "outputEdit")->toPlainText().contains("fake calibrate args"); }, 8000));
      QTest::mouseClick(child<QPushButton>(&tab_, "stopButton"), Qt::LeftButton);
    }
    ASSERT_TRUE(waitFor([&]() { return !tab_.running(); }, 10000));
    qunsetenv("FAKE_CALIBRATE_SLEEP");
  }
  QString verdictText() { return child<QLabel>(&tab_, "resultsVerdictLabel")->text(); }
  QString summaryText() { return child<QLabel>(&tab_, "resultsSummaryLabel")->text(); }
  QStringList leftovers() { return QDir(dir_.path()).entryList({ ".*partial*" }, QDir::Files | QDir::Hidden); }

  QTemporaryDir dir_;
  QString dataset_, target_;
  CalibrationTab tab_;
};
}  // namespace

TEST_F(ResultsTest, EachVerdictIsShownPlainly)
{
  run("converged");
  EXPECT_TRUE(verdictText().contains("<b>converged</b>")) << verdictText();
  EXPECT_TRUE(verdictText().contains("#2e7d32"));
  EXPECT_TRUE(runStatus(tab_).contains("finished")) << runStatus(tab_);
  const QStringList converged = issues(tab_);
  EXPECT_TRUE(converged.filter("✗ rejected: collection 007, hand_camera — 152σ").size() == 1) << converged.join('\n');
  EXPECT_TRUE(converged.filter("normalised RMS 151.5 > 10").size() == 1) << "the reason is listed";
  EXPECT_TRUE(converged.filter("– dropped: collection 003 — incomplete: not detected by lidar2d").size() == 1);
  EXPECT_TRUE(converged.filter("dropped: collection 007 — every detection rejected").size() == 1);

  run("converged_with_outliers");
  const QString cwo = verdictText();
  EXPECT_TRUE(cwo.contains("converged with outliers: 007 (hand_camera 152σ, world_camera 132σ)")) << cwo;
  EXPECT_FALSE(cwo.contains("<b>")) << "never bold 'converged' when there are outliers";
  EXPECT_TRUE(cwo.contains("#e68a00")) << "amber";
  EXPECT_TRUE(cwo.contains("exit code 3"));
  EXPECT_TRUE(runStatus(tab_).contains("converged with outliers (exit code 3)")) << runStatus(tab_);
  EXPECT_FALSE(runStatus(tab_).contains("failed")) << "exit code 3 is not a failure to run";
  EXPECT_TRUE(issues(tab_).filter("⚠ outlier: collection 007, hand_camera — 152σ").size() == 1) << issues(tab_).join('\n');
  EXPECT_TRUE(issues(tab_).filter("· outlier: collection 012, lidar3d — 3.4σ").size() == 1) << issues(tab_).join('\n');

  run("failed");
  EXPECT_TRUE(verdictText().contains("✗ failed")) << verdictText();
  EXPECT_TRUE(verdictText().contains("#c62828"));
  EXPECT_TRUE(summaryText().contains("unobservable: lidar2d")) << summaryText();
  EXPECT_TRUE(runStatus(tab_).contains("failed (exit code 1)")) << runStatus(tab_);
  EXPECT_EQ(child<QTableWidget>(&tab_, "resultsTable")->rowCount(), 0);

  run("converged", true);
  EXPECT_TRUE(verdictText().contains("■ stopped")) << verdictText() << " / " << summaryText() << " / " << runStatus(tab_);
  EXPECT_TRUE(runStatus(tab_).contains("Stopped after")) << runStatus(tab_);
}

TEST_F(ResultsTest, OutputIsOnBesideTheDatasetAndOnlyAConvergedRunReplacesIt)
{
  auto* ox = child<QLineEdit>(&tab_, "arg_output_xacro");
  EXPECT_EQ(ox->text(), target_) << "-ox suggested beside the dataset, named after the description";
  ASSERT_EQ(flagItem(tab_, "output_xacro")->checkState(), Qt::Checked) << "-ox on by default";
  const QStringList args = tab_.arguments();
  ASSERT_TRUE(args.contains("-ox"));
  EXPECT_EQ(args[args.indexOf("-ox") + 1], target_);

  run("converged");
  EXPECT_TRUE(readFile(target_).contains("calibrated by the fake calibrate"));
  EXPECT_TRUE(summaryText().contains("Calibrated description written to " + target_)) << summaryText();
  EXPECT_TRUE(leftovers().isEmpty()) << leftovers().join(' ');

  for (const char* verdict : { "failed", "stopped", "converged_with_outliers" })
  {
    write(target_, "previous good calibration");
    run(verdict, QString(verdict) == "stopped");
    EXPECT_EQ(readFile(target_), "previous good calibration") << verdict << ": the previous description was overwritten";
    EXPECT_TRUE(summaryText().contains(target_ + " was left as it was")) << verdict << ": " << summaryText();
    EXPECT_TRUE(runStatus(tab_).contains("left as it was")) << verdict << ": " << runStatus(tab_);
    EXPECT_TRUE(leftovers().isEmpty()) << verdict << ": " << leftovers().join(' ');
  }
  const QString aside = dir_.filePath("demo_robot_calibrated.with_outliers.urdf");
  EXPECT_TRUE(readFile(aside).contains("calibrated by the fake calibrate")) << "the outlier result is kept beside it";
  EXPECT_TRUE(summaryText().contains(aside)) << summaryText();

  // A path the user chose is kept when the dataset moves; unticking -ox is remembered.
  ox->setText("/elsewhere/mine.urdf");
  flagItem(tab_, "output_xacro")->setCheckState(Qt::Unchecked);
  tab_.setDataset({ "000" }, dir_.filePath("other/dataset.json"));
  EXPECT_EQ(ox->text(), "/elsewhere/mine.urdf");
  EXPECT_FALSE(tab_.arguments().contains("-ox"));
}

TEST_F(ResultsTest, GroundTruthBesideTheDatasetFillsTheErrorColumn)
{
  const QString truth = dir_.filePath("ground_truth.json");
  write(truth, "{}");
  EXPECT_FALSE(tab_.arguments().contains("-gt"));
  tab_.setDataset({ "000", "001" }, dataset_, truth);
  const QStringList args = tab_.arguments();
  ASSERT_TRUE(args.contains("-gt")) << args.join(' ');
  EXPECT_EQ(args[args.indexOf("-gt") + 1], truth);
  run("converged");
  auto* table = child<QTableWidget>(&tab_, "resultsTable");
  ASSERT_EQ(table->rowCount(), 2);
  EXPECT_EQ(table->item(0, 4)->text(), "0.50 / 0.020");
  EXPECT_EQ(table->item(1, 4)->text(), "1.90 / 0.080");
  // The user turns it off: a new dataset message does not turn it on again.
  flagItem(tab_, "ground_truth")->setCheckState(Qt::Unchecked);
  tab_.setDataset({ "000", "001", "002" }, dataset_, truth);
  EXPECT_FALSE(tab_.arguments().contains("-gt"));
}

TEST_F(ResultsTest, ChoosingAFileWithTheButtonTicksItsFlag)
{
  flagItem(tab_, "output_xacro")->setCheckState(Qt::Unchecked);
  ASSERT_FALSE(tab_.arguments().contains("-ox"));
  const QString chosen = dir_.filePath("chosen.urdf");
  auto seen = std::make_shared<bool>(false);
  auto* timer = new QTimer;
  QObject::connect(timer, &QTimer::timeout, [timer, seen, chosen]() {
    auto* dlg = qobject_cast<QFileDialog*>(QApplication::activeModalWidget());
    if (!dlg)
      return;
    *seen = true;
    timer->stop();
    timer->deleteLater();
    if (auto* name = dlg->findChild<QLineEdit*>("fileNameEdit"))
    {
      name->clear();
      QTest::keyClicks(name, chosen);
    }
    else
      dlg->selectFile(chosen);
    static_cast<QDialog*>(dlg)->accept();
  });
  timer->start(20);
  QTest::mouseClick(child<QToolButton>(&tab_, "arg_output_xacro_browse"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return *seen; }, 5000)) << "no file dialog";
  pump(100);
  EXPECT_EQ(child<QLineEdit>(&tab_, "arg_output_xacro")->text(), chosen);
  EXPECT_EQ(flagItem(tab_, "output_xacro")->checkState(), Qt::Checked) << "choosing a file ticks -ox";
  const QStringList args = tab_.arguments();
  ASSERT_TRUE(args.contains("-ox"));
  EXPECT_EQ(args[args.indexOf("-ox") + 1], chosen);
}

TEST_F(ResultsTest, ExclusionsAndMaxIterationsCanBeGiven)
{
  auto* csf = child<QLineEdit>(&tab_, "arg_collection_selection_function");
  csf->clear();
  QTest::keyClicks(csf, "!7");
  EXPECT_FALSE(csf->property("invalid").toBool()) << "'!7' (all but 7) is a selection";
  QStringList args = tab_.arguments();
  ASSERT_TRUE(args.contains("-csf"));
  EXPECT_EQ(args[args.indexOf("-csf") + 1], "!7");
  EXPECT_TRUE(tab_.commandLine().contains("-csf '!7'")) << tab_.commandLine();
  auto* mi = child<QSpinBox>(&tab_, "arg_max_iterations");
  mi->setValue(500);
  args = tab_.arguments();
  ASSERT_TRUE(args.contains("-mi"));
  EXPECT_EQ(args[args.indexOf("-mi") + 1], "500");
}

TEST_F(ResultsTest, ResultsAreKeptForTheNextSession)
{
  run("converged_with_outliers");
  const QString kept = dir_.filePath(CalibrationTab::kResultsName);
  EXPECT_EQ(tab_.lastResultsFile(), kept);
  EXPECT_TRUE(readFile(kept).contains("converged_with_outliers"));
  rviz::Config config;
  tab_.save(config);
  CalibrationTab reopened;
  reopened.load(config);
  auto* table = child<QTableWidget>(&reopened, "resultsTable");
  EXPECT_EQ(table->rowCount(), 2) << "the last results' table is shown again";
  EXPECT_TRUE(child<QLabel>(&reopened, "resultsVerdictLabel")->text().contains("converged with outliers: 007"));
  EXPECT_EQ(reopened.lastResultsFile(), kept);
}

TEST(ProgressCharts, TheMetreAxisHasUsableTicksAndTheLegendWraps)
{
  ProgressCharts charts;
  charts.resize(380, 420);
  charts.show();
  const QStringList names{ "hand_camera", "world_camera", "lidar3d", "lidar2d" };
  const QStringList units{ "px", "px", "m", "m" };
  for (int i = 0; i < 20; ++i)
    charts.addIteration(i, 5e4 / (1 + i), names, { 12.0 / (1 + i) + 0.45, 9.0 / (1 + i) + 0.5, 0.08 / (1 + i) + 0.011,
                                                   0.05 / (1 + i) + 0.009 },
                        units);
  EXPECT_GE(ProgressCharts::labelledTicks(charts.metreAxis()), 3)
      << "metre axis " << charts.metreAxis()->min() << "–" << charts.metreAxis()->max() << " base " << charts.metreAxis()->base();
  EXPECT_GE(ProgressCharts::labelledTicks(charts.pixelAxis()), 3);
  auto* legend = child<QLabel>(&charts, "sensorLegend");
  pump(50);
  for (const QString& n : names)
    EXPECT_TRUE(legend->text().contains(n)) << legend->text();
  EXPECT_GE(legend->height(), legend->heightForWidth(legend->width())) << "the legend is clipped";
  EXPECT_LE(legend->width(), charts.width());
}
