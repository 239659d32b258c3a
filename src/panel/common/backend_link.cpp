#include "atom_rviz_calibration/common/backend_link.h"

#include <QFutureWatcher>
#include <QThreadPool>

#include <algorithm>
#include <QtConcurrent/QtConcurrent>

#include <ros/master.h>

namespace atom_rviz_calibration
{
BackendLink::BackendLink(const QString& node_name, const QString& launch_hint, QObject* parent)
  : QObject(parent)
  , node_name_(node_name)
  , launch_hint_(launch_hint)
  , call_pool_(new QThreadPool)
  , poll_pool_(new QThreadPool)
  , clients_(std::make_shared<ServiceClients>())
{
  call_pool_->setMaxThreadCount(1);
  poll_pool_->setMaxThreadCount(1);
  connect(&poll_timer_, &QTimer::timeout, this, &BackendLink::pollNow);
}

BackendLink::~BackendLink()
{
  poll_timer_.stop();
  call_pool_->clear();
  poll_pool_->clear();
  // A roscpp service call has no timeout: if one is stuck, do not hang RViz on exit waiting
  // for it. Its job holds only shared data, so leaking the pool is safe.
  if (call_pool_->waitForDone(300))
    delete call_pool_;
  if (poll_pool_->waitForDone(300))
    delete poll_pool_;
}

QString BackendLink::notRunningMessage() const
{
  return QStringLiteral("%1 is not running — start it with: %2").arg(node_name_, launch_hint_);
}

void BackendLink::call(Job job, Done done, int deadline_ms)
{
  auto finished = std::make_shared<bool>(false);
  auto* watcher = new QFutureWatcher<CallResult>(this);
  ++pending_;
  if (pending_ == 1)
    Q_EMIT busyChanged(true);

  auto settle = [this, finished, done](const CallResult& r) {
    if (*finished)
      return;  // the other path (deadline or result) already answered: discard
    *finished = true;
    if (--pending_ == 0)
      Q_EMIT busyChanged(false);
    done(r);
  };
  connect(watcher, &QFutureWatcher<CallResult>::finished, this, [watcher, settle]() {
    settle(watcher->result());
    watcher->deleteLater();
  });
  QTimer::singleShot(deadline_ms, this, [this, settle, deadline_ms]() {
    CallResult r;
    r.timed_out = true;
    r.message = QStringLiteral("%1 did not answer within %2 s").arg(node_name_).arg(deadline_ms / 1000.0, 0, 'g', 2);
    settle(r);
  });
  auto clients = clients_;
  watcher->setFuture(QtConcurrent::run(call_pool_, [job, clients]() { return job(*clients); }));
}

void BackendLink::startPolling(Probe probe, int interval_ms)
{
  probe_ = std::move(probe);
  interval_ms_ = interval_ms;
  since_start_.start();
  // While the node is not up yet at start-up (it is usually being launched with RViz), look more
  // often, so the tab is usable as soon as the node is.
  poll_timer_.start(std::min(interval_ms, kStartupPollMs));
  pollNow();
}

void BackendLink::pollNow()
{
  if (!probe_ || probing_)
    return;
  probing_ = true;
  auto* watcher = new QFutureWatcher<bool>(this);
  connect(watcher, &QFutureWatcher<bool>::finished, this, [this, watcher]() {
    probing_ = false;
    const bool now = watcher->result();
    watcher->deleteLater();
    if ((now || since_start_.elapsed() > kStartupWindowMs) && poll_timer_.interval() != interval_ms_)
      poll_timer_.setInterval(interval_ms_);
    if (!known_ || now != available_)
    {
      known_ = true;
      available_ = now;
      Q_EMIT availabilityChanged(now);
    }
  });
  watcher->setFuture(QtConcurrent::run(poll_pool_, probe_));
}

bool topicIsPublished(const std::string& topic)
{
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = "";
  if (!ros::master::execute("getPublishedTopics", args, result, payload, false))
    return false;
  for (int i = 0; i < payload.size(); ++i)
    if (static_cast<std::string>(payload[i][0]) == topic)
      return true;
  return false;
}

bool serviceIsAdvertised(const std::string& service)
{
  return ros::service::exists(service, false);
}

GuiCallbackQueue::GuiCallbackQueue(QObject* parent, int period_ms) : QObject(parent)
{
  connect(&timer_, &QTimer::timeout, this, [this]() { queue_.callAvailable(ros::WallDuration(0)); });
  timer_.start(period_ms);
}

}  // namespace atom_rviz_calibration
