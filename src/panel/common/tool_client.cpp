#include "atom_rviz_calibration/common/tool_client.h"

#include <QDir>
#include <QFileInfo>
#include <QJsonDocument>
#include <QProcessEnvironment>
#include <QTimer>

#include <ros/console.h>

#include "atom_rviz_calibration/common/qt_compat.h"

namespace atom_rviz_calibration
{
namespace
{
QJsonObject failure(const QString& error)
{
  return QJsonObject{ { "ok", false }, { "error", error } };
}

QString tail(const QByteArray& bytes, int max_chars = 400)
{
  QString s = QString::fromUtf8(bytes).trimmed();
  return s.size() > max_chars ? QStringLiteral("…") + s.right(max_chars) : s;
}
}  // namespace

QString findPackageExecutable(const QString& package, const QString& name)
{
  const QString prefixes = QProcessEnvironment::systemEnvironment().value("CMAKE_PREFIX_PATH");
  for (const QString& prefix : prefixes.split(QLatin1Char(':'), kSkipEmptyParts))
  {
    const QFileInfo candidate(QDir(prefix).filePath(QStringLiteral("lib/%1/%2").arg(package, name)));
    if (candidate.isFile() && candidate.isExecutable())
      return candidate.absoluteFilePath();
  }
  return {};
}

QString resolveTool(const QString& tool, const char* env_override, QStringList* prefix_args)
{
  prefix_args->clear();
  const QByteArray override_path = qgetenv(env_override);
  if (!override_path.isEmpty())
    return QString::fromLocal8Bit(override_path);
  const QString found = findPackageExecutable(QStringLiteral("atom_rviz_calibration"), tool);
  if (!found.isEmpty())
    return found;
  *prefix_args = QStringList{ QStringLiteral("atom_rviz_calibration"), tool };
  return QStringLiteral("rosrun");
}

JsonToolClient::JsonToolClient(const QString& tool, const char* env_override, QObject* parent) : QObject(parent)
{
  program_ = resolveTool(tool, env_override, &prefix_args_);
}

JsonToolClient::~JsonToolClient()
{
  if (process_)
  {
    process_->disconnect(this);
    process_->kill();
    process_->waitForFinished(200);
  }
}

void JsonToolClient::setCommand(const QString& program, const QStringList& prefix_args)
{
  program_ = program;
  prefix_args_ = prefix_args;
}

QString JsonToolClient::commandDescription() const
{
  return (QStringList{ program_ } + prefix_args_).join(QLatin1Char(' '));
}

bool JsonToolClient::start(const QStringList& args, const QByteArray& stdin_data, Done done, int timeout_ms)
{
  if (process_)
    return false;
  done_ = std::move(done);
  process_ = new QProcess(this);
  QProcess* p = process_;
  clock_.start();
  request_ = args.join(QLatin1Char(' '));

  connect(p, &QProcess::errorOccurred, this, [this, p](QProcess::ProcessError e) {
    if (p != process_)
      return;
    if (e == QProcess::FailedToStart)
      finish(failure(QStringLiteral("could not start %1: %2").arg(commandDescription(), p->errorString())));
  });
  connect(p, QOverload<int, QProcess::ExitStatus>::of(&QProcess::finished), this,
          [this, p](int exit_code, QProcess::ExitStatus status) {
            if (p != process_)
              return;
            const QByteArray out = p->readAllStandardOutput();
            const QByteArray err = p->readAllStandardError();
            QJsonParseError perr;
            const QJsonDocument doc = QJsonDocument::fromJson(out.trimmed(), &perr);
            if (perr.error == QJsonParseError::NoError && doc.isObject())
              finish(doc.object());
            else if (status == QProcess::CrashExit)
              finish(failure(QStringLiteral("%1 crashed: %2").arg(commandDescription(), tail(err))));
            else
              finish(failure(QStringLiteral("%1 exited with code %2 without a JSON answer: %3")
                                 .arg(commandDescription())
                                 .arg(exit_code)
                                 .arg(tail(err.isEmpty() ? out : err))));
          });
  QTimer::singleShot(timeout_ms, p, [this, p, timeout_ms]() {
    if (p != process_)
      return;
    p->kill();
    finish(failure(QStringLiteral("%1 did not finish within %2 s").arg(commandDescription()).arg(timeout_ms / 1000)));
  });

  p->start(program_, prefix_args_ + args);
  if (process_ == p && p->state() != QProcess::NotRunning)
  {
    if (!stdin_data.isEmpty())
      p->write(stdin_data);
    p->closeWriteChannel();
  }
  return true;
}

void JsonToolClient::finish(const QJsonObject& reply)
{
  ROS_DEBUG_NAMED("tools", "ATOM Calibration panel: %s %s answered in %.2f s", commandDescription().toStdString().c_str(),
                  request_.toStdString().c_str(), clock_.elapsed() / 1000.0);
  QProcess* p = process_;
  process_ = nullptr;
  if (p)
  {
    p->disconnect(this);
    p->deleteLater();
  }
  Done done = std::move(done_);
  done_ = nullptr;
  if (done)
    done(reply);
}

}  // namespace atom_rviz_calibration
