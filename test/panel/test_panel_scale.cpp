// The Collect Data tree at scale: 6 000 collections from a stand-in get_summary, the longest
// GUI-thread stall while they load and a save's time to the tree. The figures are printed as a
// table (and written to the results folder as panel_tree_scale.txt); the assertions are the bars.
#include <gtest/gtest.h>

#include <QTimer>
#include <QDir>
#include <QTimer>
#include <QElapsedTimer>
#include <QPushButton>
#include <QTest>
#include <QTreeWidget>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>

#include "atom_rviz_calibration/tabs/collect_data/collect_data_tab.h"
#include "atom_rviz_calibration/tabs/collect_data/collections_tree.h"
#include "panel_fakes.h"
#include "panel_fakes_views.h"
#include "panel_test_utils.h"

using namespace atom_rviz_calibration;
using namespace panel_test;

namespace
{
/**
 * The most CPU time the GUI thread spent between two ticks of a 5 ms timer (ms): what the panel
 * itself keeps the GUI thread busy with at once, whatever else the machine runs (a wall-clock gap
 * on a loaded machine also counts time the thread was not scheduled). Several events between two
 * ticks add up, so it never under-states a stall.
 */
class GuiWorkMeter
{
public:
  void start()
  {
    longest_ = 0.0;
    last_ = cpuMs();
    QObject::connect(&timer_, &QTimer::timeout, [this]() {
      const double now = cpuMs();
      longest_ = std::max(longest_, now - last_);
      last_ = now;
    });
    timer_.start(5);
  }
  double stop()
  {
    timer_.stop();
    timer_.disconnect();
    return std::max(longest_, cpuMs() - last_);
  }

private:
  static double cpuMs()
  {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
  }
  QTimer timer_;
  double last_ = 0.0, longest_ = 0.0;
};

double loadAverage()
{
  double l[1] = { 0.0 };
  return getloadavg(l, 1) == 1 ? l[0] : -1.0;
}
}  // namespace

TEST(CollectDataScale, SixThousandCollectionsWithoutAStallAndASaveInTheTreeWithinHalfASecond)
{
  constexpr int kCollections = 6000;
  FakeSummaryCollectData fake(kCollections);
  CollectDataTab tab;
  tab.resize(460, 760);
  tab.show();  // painted: the view's own work counts too
  tab.setConfig(demoSummary());
  pump(100);  // shown
  Heartbeat hb;
  QElapsedTimer clock;
  clock.start();
  tab.initializeRos();  // subscribes (talks to the master: RViz's start-up), then finds collect_data on a worker
  GuiWorkMeter work;
  hb.start();
  work.start();
  auto* tree = tab.findChild<QTreeWidget*>("collectionsTree");
  ASSERT_TRUE(waitFor([&]() { return tab.tree()->count() == kCollections && tab.tree()->pending() == 0; }, 30000));
  const qint64 load_ms = clock.elapsed();
  const qint64 load_stall = hb.stop();
  const double load_work = work.stop();
  ASSERT_EQ(tree->topLevelItemCount(), kCollections);
  EXPECT_EQ(tree->topLevelItem(kCollections - 1)->data(0, Qt::UserRole).toString(), "5999");
  EXPECT_EQ(tree->topLevelItem(999)->data(0, Qt::UserRole).toString(), "999");
  EXPECT_EQ(tree->topLevelItem(1000)->data(0, Qt::UserRole).toString(), "1000") << "name order past 999";
  EXPECT_EQ(fake.datasetCalls(), 0);

  // Scroll and step through it: no stall either.
  hb.start();
  work.start();
  tree->setFocus();
  tree->setCurrentItem(tree->topLevelItem(3000));
  for (int i = 0; i < 20; ++i)
  {
    QTest::keyClick(tree, Qt::Key_PageDown);
    pump(5);
  }
  const qint64 step_stall = hb.stop();
  const double step_work = work.stop();

  // A save: in the tree within 0.5 s, by the revision topic and one small summary.
  pump(300);
  const int calls_before = fake.summaryCalls();
  hb.start();
  work.start();
  clock.restart();
  QTest::mouseClick(tab.findChild<QPushButton*>("saveButton"), Qt::LeftButton);
  ASSERT_TRUE(waitFor([&]() { return tab.tree()->count() == kCollections + 1 && tab.tree()->pending() == 0; }, 5000));
  const qint64 save_ms = clock.elapsed();
  const qint64 save_stall = hb.stop();
  const double save_work = work.stop();
  EXPECT_EQ(tree->topLevelItem(kCollections)->data(0, Qt::UserRole).toString(), "6000");
  EXPECT_LE(fake.summaryCalls() - calls_before, 2) << "one or two small summaries per save";

  // A delete, the same way.
  clock.restart();
  fake.remove("3000");
  ASSERT_TRUE(waitFor([&]() { return tab.tree()->count() == kCollections; }, 5000));
  const qint64 delete_ms = clock.elapsed();

  char line[256];
  std::snprintf(line, sizeof(line), "\nCollect Data tree at 6000 collections (stand-in get_summary; load average %.1f)\n",
                loadAverage());
  std::string table = line;
  std::snprintf(line, sizeof(line), "%-40s %8s %22s %22s\n", "step", "time ms", "longest GUI work ms", "wall-clock stall ms");
  table += line;
  auto row = [&](const char* step, qint64 ms, double work_ms, qint64 stall_ms) {
    std::snprintf(line, sizeof(line), "%-40s %8s %22.1f %22lld\n", step, ms < 0 ? "-" : std::to_string(ms).c_str(),
                  work_ms, static_cast<long long>(stall_ms));
    table += line;
  };
  row("load 6000 collections (first summary)", load_ms, load_work, load_stall);
  row("select + 20 x PageDown", -1, step_work, step_stall);
  row("Save Collection -> row in the tree", save_ms, save_work, save_stall);
  std::snprintf(line, sizeof(line), "%-40s %8lld\n", "delete (revision) -> row gone", static_cast<long long>(delete_ms));
  table += line;
  table += "(longest GUI work: CPU time of the GUI thread between two ticks of a 5 ms timer; wall-clock stall: the\n"
           " longest gap of a 5 ms timer, which on a loaded machine also counts time the thread was not scheduled)\n";
  std::printf("%s", table.c_str());
  std::fflush(stdout);
  if (!g_results_dir.empty())
  {
    QDir().mkpath(QString::fromStdString(g_results_dir));
    std::ofstream(g_results_dir + "/panel_tree_scale.txt") << table;
  }
  EXPECT_LT(load_work, 50.0);
  EXPECT_LT(step_work, 50.0);
  EXPECT_LT(save_work, 50.0);
  EXPECT_LT(save_ms, 500);
  EXPECT_LT(delete_ms, 500);
}
