#include "atom_rviz_calibration/tabs/collect_data/dataset_feed.h"

#include <QDir>

#include <cstdlib>

#include <atom_rviz_calibration/GetDataset.h>
#include <atom_rviz_calibration/GetSummary.h>

namespace atom_rviz_calibration
{
namespace
{
/** collect_data's dataset.json: its ~output folder (default $ROS_HOME/atom_dataset). Asks the master. */
QString datasetPathOfNode()
{
  std::string out;
  ros::param::get("/collect_data/output", out);
  QString dir = QString::fromStdString(out);
  if (dir.isEmpty())
  {
    const char* ros_home = std::getenv("ROS_HOME");
    dir = ros_home ? QString::fromLocal8Bit(ros_home) + "/atom_dataset" : QStringLiteral("~/.ros/atom_dataset");
  }
  if (dir.startsWith("~"))
    dir = QDir::homePath() + dir.mid(1);
  return QDir(dir).filePath("dataset.json");
}
}  // namespace

DatasetFeed::DatasetFeed(BackendLink* link, QObject* parent) : QObject(parent), link_(link)
{
  qRegisterMetaType<DatasetUpdate>();
}

void DatasetFeed::initializeRos()
{
  if (queue_)
    return;
  queue_ = new GuiCallbackQueue(this);
  nh_.setCallbackQueue(queue_->queue());
  sub_ = nh_.subscribe(kRevision, 5, &DatasetFeed::onRevision, this);
}

void DatasetFeed::reset()
{
  revision_ = 0;
  announced_ = 0;
  summary_known_ = false;
  uses_summary_ = false;
  dataset_path_.clear();
  ground_truth_.clear();
}

void DatasetFeed::onRevision(const std_msgs::Int64ConstPtr& msg)
{
  announced_ = msg->data;
  if (announced_ != revision_)
    refresh(announced_ < revision_);  // a revision that went back: collect_data restarted
}

void DatasetFeed::refresh(bool full)
{
  if (in_flight_)
  {
    again_ = true;
    again_full_ = again_full_ || full;
    return;
  }
  in_flight_ = true;
  const qint64 since = full ? 0 : revision_;
  const QStringList order = sensor_order_;
  const bool probe = !summary_known_;
  const bool use_summary = uses_summary_;
  const QString path = dataset_path_;
  link_->call(
      [since, order, probe, use_summary, path](ServiceClients& clients) {
        if ((probe && serviceIsAdvertised(kSummary)) || (!probe && use_summary))
        {
          CallResult r = computeSummary(clients, since, order, probe);
          if (r.ok && path.isEmpty())
          {
            DatasetUpdate u = r.payload.value<DatasetUpdate>();
            u.summary.dataset_path = datasetPathOfNode();
            u.summary.ground_truth = findGroundTruth(u.summary.dataset_path);
            r.payload = QVariant::fromValue(u);
          }
          return r;
        }
        return computeDataset(clients);
      },
      [this](const CallResult& r) { onDone(r); });
}

CallResult DatasetFeed::computeSummary(ServiceClients& clients, qint64 since, const QStringList& order, bool)
{
  GetSummary srv;
  srv.request.since_revision = since;
  CallResult r = clients.call(kSummary, srv);
  if (!r.answered)
    return r;
  if (!srv.response.success)
  {
    r.message = QStringLiteral("get_summary refused: %1").arg(QString::fromStdString(srv.response.message));
    return r;
  }
  DatasetUpdate u;
  u.from_summary = true;
  u.full = srv.response.full || since == 0;
  u.revision = srv.response.revision;
  u.n_collections = srv.response.n_collections;
  u.summary = summariseRows(QByteArray::fromStdString(srv.response.rows_json), order);
  for (const std::string& k : srv.response.removed)
    u.removed << QString::fromStdString(k);
  r.ok = u.summary.ok;
  r.message = u.summary.error;
  r.payload = QVariant::fromValue(u);
  return r;
}

CallResult DatasetFeed::computeDataset(ServiceClients& clients)
{
  GetDataset srv;
  CallResult r = clients.call("/collect_data/get_dataset", srv);
  if (!r.answered)
    return r;
  if (!srv.response.success)
  {
    r.message = "collect_data has no dataset to give (get_dataset answered success: false)";
    return r;
  }
  // Parsing a dataset of many collections takes a while: here, off the GUI thread.
  DatasetUpdate u;
  u.summary = summariseDataset(QByteArray::fromStdString(srv.response.dataset_json));
  u.summary.ground_truth = findGroundTruth(u.summary.dataset_path);
  u.n_collections = u.summary.collections.size();
  r.ok = u.summary.ok;
  r.message = u.summary.error;
  r.payload = QVariant::fromValue(u);
  return r;
}

void DatasetFeed::onDone(const CallResult& r)
{
  in_flight_ = false;
  if (r.ok)
  {
    DatasetUpdate u = r.payload.value<DatasetUpdate>();
    summary_known_ = true;
    uses_summary_ = u.from_summary;
    if (u.from_summary && !u.summary.dataset_path.isEmpty())
    {
      dataset_path_ = u.summary.dataset_path;
      ground_truth_ = u.summary.ground_truth;
    }
    else if (u.from_summary)
    {
      u.summary.dataset_path = dataset_path_;
      u.summary.ground_truth = ground_truth_;
    }
    revision_ = u.revision;
    Q_EMIT updated(u);
  }
  else
    Q_EMIT failed(r.message);
  if (again_ || (r.ok && uses_summary_ && announced_ > revision_))
  {
    const bool full = again_full_;
    again_ = again_full_ = false;
    refresh(full);
  }
}

}  // namespace atom_rviz_calibration
