#include "atom_rviz_calibration/tabs/calibration/run_control.h"

#include <QLabel>
#include <QPlainTextEdit>
#include <QScrollBar>
#include <QTimer>

#include "atom_rviz_calibration/common/tool_client.h"

namespace atom_rviz_calibration
{
namespace
{
constexpr int kKillAfterMs = 3000;
}  // namespace

RunControl::RunControl(QPlainTextEdit* output, QLabel* status, QObject* parent)
  : QObject(parent), output_(output), status_(status)
{
}

RunControl::~RunControl()
{
  if (process_)
  {
    process_->disconnect(this);
    process_->kill();
    process_->waitForFinished(500);
  }
}

void RunControl::setCommand(const QString& program, const QStringList& prefix_args)
{
  program_ = program;
  prefix_args_ = prefix_args;
  custom_command_ = true;
}

void RunControl::start(const QStringList& args, const QString& shown)
{
  if (running())
    return;
  output_->clear();
  stop_requested_ = false;
  auto* p = new QProcess(this);
  process_ = p;
  p->setProcessChannelMode(QProcess::MergedChannels);
  connect(p, &QProcess::readyReadStandardOutput, this, &RunControl::onOutput);
  connect(p, QOverload<int, QProcess::ExitStatus>::of(&QProcess::finished), this, &RunControl::onFinished);
  connect(p, &QProcess::errorOccurred, this, [this, p](QProcess::ProcessError e) {
    if (e != QProcess::FailedToStart || p != process_)
      return;
    setStatus(QStringLiteral("Could not start %1: %2").arg(p->program(), p->errorString()), true);
    process_ = nullptr;
    p->deleteLater();
    Q_EMIT runningChanged(false);
    Q_EMIT startFailed();
  });
  output_->appendPlainText("$ " + shown);
  clock_.start();
  QStringList prefix;
  const QString program = custom_command_ ? program_ : resolveTool("calibrate", "ATOM_CALIBRATE", &prefix);
  p->start(program, (custom_command_ ? prefix_args_ : prefix) + args);
  setStatus("Running calibrate…");
  Q_EMIT runningChanged(true);
}

void RunControl::stop()
{
  if (!process_)
    return;
  stop_requested_ = true;
  setStatus("Stopping calibrate…");
  process_->terminate();
  QPointer<QProcess> p = process_;
  QTimer::singleShot(kKillAfterMs, this, [p]() {
    if (p && p->state() != QProcess::NotRunning)
      p->kill();
  });
}

void RunControl::onOutput()
{
  if (!process_)
    return;
  const QString text = QString::fromUtf8(process_->readAllStandardOutput());
  QScrollBar* bar = output_->verticalScrollBar();
  const bool at_end = bar->value() == bar->maximum();
  output_->moveCursor(QTextCursor::End);
  output_->insertPlainText(text);
  if (at_end)
    bar->setValue(bar->maximum());
}

void RunControl::onFinished(int exit_code, QProcess::ExitStatus status)
{
  QProcess* p = process_;
  if (!p)
    return;
  onOutput();
  process_ = nullptr;
  p->deleteLater();
  const double secs = clock_.elapsed() / 1000.0;
  const bool crashed = status == QProcess::CrashExit;
  if (stop_requested_)
    setStatus(QStringLiteral("Stopped after %1 s.").arg(secs, 0, 'f', 1), true);
  else if (crashed)
    setStatus(QStringLiteral("calibrate crashed after %1 s (see Output).").arg(secs, 0, 'f', 1), true);
  else if (exit_code == 3)
    setStatus(QStringLiteral("calibrate finished in %1 s: converged with outliers (exit code 3) — see Results.")
                  .arg(secs, 0, 'f', 1),
              true, true);
  else if (exit_code != 0)
    setStatus(QStringLiteral("calibrate failed (exit code %1) after %2 s — see Output.").arg(exit_code).arg(secs, 0, 'f', 1),
              true);
  else
    setStatus(QStringLiteral("calibrate finished in %1 s.").arg(secs, 0, 'f', 1));
  Q_EMIT runningChanged(false);
  Q_EMIT finished(crashed ? -1 : exit_code, secs);
}

void RunControl::setStatus(const QString& text, bool error, bool warning)
{
  status_->setText(text);
  status_->setStyleSheet(!error ? "" : warning ? "color: #e68a00;" : "color: #c62828;");
}

}  // namespace atom_rviz_calibration
