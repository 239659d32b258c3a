#include "atom_rviz_calibration/tabs/configuration/live_check.h"

#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonDocument>

#include "atom_rviz_calibration/common/tool_client.h"

namespace atom_rviz_calibration
{
namespace
{
/** argparse's answer to a flag it does not know. */
bool refusedDryRun(const QJsonObject& reply)
{
  const QString error = reply.value("error").toString();
  return !reply.value("ok").toBool() && !reply.contains("problems") &&
         (error.contains("unrecognized arguments") || error.contains("--dry-run"));
}

QJsonArray withPath(const QJsonArray& problems, const QString& copy, const QString& path)
{
  QJsonArray out;
  for (const QJsonValue& p : problems)
  {
    QJsonObject o = p.toObject();
    o.insert("message", o.value("message").toString().replace(copy, path));
    out.append(o);
  }
  return out;
}
}  // namespace

LiveCheck::LiveCheck(ConfigToolClient* tool, QObject* parent) : QObject(parent), tool_(tool)
{
  timer_.setSingleShot(true);
  connect(&timer_, &QTimer::timeout, this, &LiveCheck::run);
}

LiveCheck::~LiveCheck()
{
  if (!path_.isEmpty())
    QFile::remove(copyPath());  // a check still running when the panel goes
}

void LiveCheck::setPath(const QString& path)
{
  path_ = path;
  cancel();
}

void LiveCheck::schedule(const QJsonObject& changes)
{
  changes_ = changes;
  ++generation_;
  if (mode_ != Mode::Off && !path_.isEmpty())
    timer_.start(kDebounceMs);
}

void LiveCheck::cancel()
{
  timer_.stop();
  ++generation_;
  rerun_ = false;
}

bool LiveCheck::busy() const
{
  return timer_.isActive() || tool_->busy() || rerun_;
}

QString LiveCheck::copyPath() const
{
  if (path_.isEmpty())
    return {};
  const QFileInfo info(path_);
  return info.absoluteDir().filePath(
      QStringLiteral(".%1.check-%2.yml").arg(info.completeBaseName()).arg(QCoreApplication::applicationPid()));
}

void LiveCheck::run()
{
  if (path_.isEmpty() || mode_ == Mode::Off)
    return;
  if (tool_->busy())
  {
    rerun_ = true;  // the answer to the running check starts this one
    return;
  }
  rerun_ = false;
  const QByteArray body = QJsonDocument(QJsonObject{ { "changes", changes_ } }).toJson(QJsonDocument::Compact);
  const int generation = generation_;
  if (mode_ != Mode::Copy)
  {
    tool_->start({ "save", "--dry-run", path_ }, body,
                 [this, generation](const QJsonObject& r) { onReply(r, generation, QString()); });
    return;
  }
  const QString copy = copyPath();
  QFile::remove(copy);
  if (!QFile::copy(path_, copy))
  {
    mode_ = Mode::Off;
    Q_EMIT unavailable(QStringLiteral("no live check: config_tool has no save --dry-run and %1 is not writable "
                                      "(Update File still checks every value)")
                           .arg(QFileInfo(path_).absolutePath()));
    return;
  }
  tool_->start({ "save", copy }, body, [this, generation, copy](const QJsonObject& r) { onReply(r, generation, copy); });
}

void LiveCheck::onReply(const QJsonObject& reply, int generation, const QString& copy)
{
  if (!copy.isEmpty())
    QFile::remove(copy);
  if (mode_ == Mode::Unknown)
  {
    if (refusedDryRun(reply))
    {
      mode_ = Mode::Copy;  // an older config_tool: check a copy instead
      run();
      return;
    }
    mode_ = Mode::DryRun;
  }
  if (generation == generation_)
  {
    if (reply.value("ok").toBool())
      Q_EMIT checked(QJsonArray());
    else if (reply.contains("problems"))
      Q_EMIT checked(copy.isEmpty() ? reply.value("problems").toArray()
                                    : withPath(reply.value("problems").toArray(), copy, path_));
    else
      Q_EMIT unavailable(QStringLiteral("could not check the edits: %1")
                             .arg(reply.value("error").toString("config_tool gave no reason")));
  }
  if (rerun_)
    timer_.start(0);  // edits came while this check ran, and their pause is over
}

}  // namespace atom_rviz_calibration
