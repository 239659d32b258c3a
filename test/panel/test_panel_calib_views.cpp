// Qt-level tests of the Calibration tab's newer views, against the fake calibrate: the quality
// verdict per sensor, the way out of "did not converge" (-mi), the Live view switch built from the
// flag description (-rv) and the before / after view collect_data shows after a run
// (/collect_data/show_collection with the run's results file).
#include <gtest/gtest.h>

#include <QCheckBox>
#include <QComboBox>
#include <QFile>
#include <QLabel>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>

#include <mutex>

#include "atom_rviz_calibration/tabs/calibration/argument_table.h"
#include "atom_rviz_calibration/tabs/calibration/calibration_tab.h"
#include "atom_rviz_calibration/tabs/calibration/results_rviz.h"
#include "panel_fakes.h"
#include "panel_test_utils.h"

#if __has_include(<atom_rviz_calibration/ShowCollection.h>)
#include <atom_rviz_calibration/ShowCollection.h>
#define HAVE_SHOW_COLLECTION 1
#endif

using namespace atom_rviz_calibration;
using namespace panel_test;

namespace
{
/** A Calibration tab on the fake calibrate with a dataset of collections 000, 001, 003. */
class CalibViewsTest : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ASSERT_TRUE(dir_.isValid());
    dataset_ = dir_.filePath("dataset.json");
    QFile f(dataset_);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write("{}");
  }
  void TearDown() override
  {
    qunsetenv("FAKE_CALIBRATE_VERDICT");
    qunsetenv("FAKE_CALIBRATE_FLAGS");
  }
  void make(const char* flags_mode = nullptr)
  {
    if (flags_mode)
      qputenv("FAKE_CALIBRATE_FLAGS", flags_mode);
    tab_ = std::make_unique<CalibrationTab>();
    tab_->setCalibrateCommand(QString::fromStdString(g_fake_calibrate), {});
    ASSERT_TRUE(waitFor([&]() { return tab_->flagsDone(); }, 15000) && tab_->flagsReady());
    qunsetenv("FAKE_CALIBRATE_FLAGS");
    tab_->setConfig(demoSummary());
    tab_->setDataset({ "000", "001", "003" }, dataset_);
  }
  void run(const char* verdict = "converged")
  {
    qputenv("FAKE_CALIBRATE_VERDICT", verdict);
    QTest::mouseClick(child<QPushButton>(tab_.get(), "calibrateButton"), Qt::LeftButton);
    ASSERT_TRUE(tab_->running());
    ASSERT_TRUE(waitFor([&]() { return !tab_->running(); }, 10000));
  }
  QString summary() { return child<QLabel>(tab_.get(), "resultsSummaryLabel")->text(); }
  QString note() { return child<QLabel>(tab_.get(), "resultsRvizNote")->text(); }

  QTemporaryDir dir_;
  QString dataset_;
  std::unique_ptr<CalibrationTab> tab_;
};

#ifdef HAVE_SHOW_COLLECTION
/** A recording /collect_data/show_collection. */
class FakeShowCollection
{
public:
  explicit FakeShowCollection(bool succeed = true)
  {
    server_ = ros::NodeHandle().advertiseService<ShowCollection::Request, ShowCollection::Response>(
        ResultsInRviz::kShowService, [this, succeed](ShowCollection::Request& req, ShowCollection::Response& res) {
          std::lock_guard<std::mutex> lock(mutex_);
          calls_.push_back(req);
          res.success = succeed;
          res.message = succeed ? "published 2 images, 1 cloud, 9 markers" : "no collection '" + req.collection_name + "'";
          return true;
        });
  }
  std::vector<ShowCollection::Request> calls()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return calls_;
  }

private:
  ros::ServiceServer server_;
  std::mutex mutex_;
  std::vector<ShowCollection::Request> calls_;
};
#endif
}  // namespace

TEST_F(CalibViewsTest, EachSensorGetsAQualityVerdict)
{
  make();
  run();
  auto* table = child<QTableWidget>(tab_.get(), "resultsTable");
  ASSERT_EQ(table->rowCount(), 2);
  ASSERT_EQ(table->columnCount(), 6);
  EXPECT_EQ(table->horizontalHeaderItem(5)->text(), "Quality");
  EXPECT_TRUE(table->horizontalHeaderItem(5)->toolTip().contains("green ≤ 1.5, amber ≤ 3"))
      << table->horizontalHeaderItem(5)->toolTip();
  // hand_camera: 0.412 px / 0.5 px; lidar3d: 10.2 mm / 10 mm; both with sub-mm σ.
  EXPECT_EQ(table->item(0, 5)->text(), "✓ good · 0.8");
  EXPECT_EQ(table->item(1, 5)->text(), "✓ good · 1.0");
  EXPECT_EQ(table->item(0, 5)->foreground().color(), QColor("#2e7d32"));
  EXPECT_TRUE(table->item(1, 5)->toolTip().contains("Pose σ 1.20 mm")) << table->item(1, 5)->toolTip();
}

TEST_F(CalibViewsTest, DidNotConvergeOffersToRaiseMaxIterations)
{
  make();
  run("not_converged");
  EXPECT_TRUE(summary().contains("did not converge in 100 iterations")) << summary();
  EXPECT_TRUE(summary().contains("Raise -mi")) << summary();
  EXPECT_TRUE(summary().contains("href=\"max-iterations:200\"")) << summary();
  EXPECT_FALSE(tab_->arguments().contains("-mi"));
  Q_EMIT child<QLabel>(tab_.get(), "resultsSummaryLabel")->linkActivated("max-iterations:200");
  const QStringList args = tab_->arguments();
  ASSERT_TRUE(args.contains("-mi")) << args.join(' ');
  EXPECT_EQ(args[args.indexOf("-mi") + 1], "200");
  EXPECT_TRUE(runStatus(*tab_).contains("-mi 200")) << runStatus(*tab_);
  run("not_converged");
  EXPECT_TRUE(summary().contains("did not converge in 200 iterations")) << "calibrate got -mi 200: " << summary();
  EXPECT_TRUE(summary().contains("max-iterations:400")) << summary();
}

TEST_F(CalibViewsTest, LiveViewOnlyWhenCalibrateDescribesIt)
{
  make();
  auto* live = child<QCheckBox>(tab_.get(), "liveViewCheck");
  EXPECT_TRUE(live->isHidden()) << "a calibrate without -rv: no switch";

  make("with-rv");
  live = child<QCheckBox>(tab_.get(), "liveViewCheck");
  ASSERT_FALSE(live->isHidden());
  EXPECT_FALSE(live->isChecked());
  EXPECT_FALSE(tab_->arguments().contains("-rv"));
  QTest::mouseClick(live, Qt::LeftButton);
  EXPECT_TRUE(tab_->arguments().contains("-rv")) << tab_->arguments().join(' ');
  EXPECT_TRUE(tab_->commandLine().contains(" -rv")) << tab_->commandLine();
  flagItem(*tab_, ResultsInRviz::kLiveViewDest)->setCheckState(Qt::Unchecked);
  EXPECT_FALSE(live->isChecked()) << "the switch follows the flag's row";
  EXPECT_FALSE(tab_->arguments().contains("-rv"));
  run();
  EXPECT_FALSE(child<QPlainTextEdit>(tab_.get(), "outputEdit")->toPlainText().contains("-rv"));
  QTest::mouseClick(live, Qt::LeftButton);
  run();
  EXPECT_TRUE(child<QPlainTextEdit>(tab_.get(), "outputEdit")->toPlainText().contains("fake calibrate args: ") &&
              child<QPlainTextEdit>(tab_.get(), "outputEdit")->toPlainText().contains(" -rv"))
      << child<QPlainTextEdit>(tab_.get(), "outputEdit")->toPlainText();
}

#ifdef HAVE_SHOW_COLLECTION
TEST_F(CalibViewsTest, AfterARunCollectDataShowsACollectionBeforeAndAfter)
{
  make();
  {
    // Nobody serves show_collection: the note says so, the run is still fine.
    run();
    ASSERT_TRUE(waitFor([&]() { return note().contains("No before / after view"); }, 5000)) << note();
    EXPECT_TRUE(note().contains("not advertised")) << note();
  }
  FakeShowCollection server;
  // The Collect Data tab's selection is 003, which calibrate dropped: the first kept one is shown.
  tab_->setSelectedCollection("003");
  run();
  ASSERT_TRUE(waitFor([&]() { return server.calls().size() == 1; }, 5000)) << note();
  EXPECT_EQ(server.calls()[0].collection_name, "000");
  EXPECT_EQ(QString::fromStdString(server.calls()[0].results_file), tab_->lastResultsFile());
  EXPECT_TRUE(QFile::exists(tab_->lastResultsFile()));
  ASSERT_TRUE(waitFor([&]() { return note().contains("RViz shows collection 000"); }, 3000)) << note();
  EXPECT_TRUE(note().contains("before / after")) << note();

  // Another collection, by hand.
  child<QComboBox>(tab_.get(), "resultsCollectionCombo")->setCurrentText("001");
  QTest::mouseClick(child<QPushButton>(tab_.get(), "showCollectionButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return server.calls().size() == 2; }, 5000)) << note();
  EXPECT_EQ(server.calls()[1].collection_name, "001");

  // A failed or stopped run shows nothing new.
  run("failed");
  pump(300);
  EXPECT_EQ(server.calls().size(), 2u);
}

TEST_F(CalibViewsTest, ARefusedShowIsSaidInRed)
{
  make();
  FakeShowCollection server(false);
  run();
  ASSERT_TRUE(waitFor([&]() { return note().contains("did not show collection 000"); }, 5000)) << note();
  EXPECT_TRUE(note().contains("no collection '000'")) << note();
  EXPECT_TRUE(child<QLabel>(tab_.get(), "resultsRvizNote")->styleSheet().contains("#c62828"));
}
#endif
