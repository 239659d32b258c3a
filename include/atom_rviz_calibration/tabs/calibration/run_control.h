#pragma once

#include <QElapsedTimer>
#include <QObject>
#include <QPointer>
#include <QProcess>
#include <QStringList>

class QLabel;
class QPlainTextEdit;

namespace atom_rviz_calibration
{
/**
 * @brief Runs calibrate as a child process (an argument list, never a shell), streams its output
 * and stops it on request (SIGTERM, then SIGKILL after a grace period).
 *
 * By default it runs what `rosrun atom_rviz_calibration calibrate` would run (the environment
 * variable ATOM_CALIBRATE overrides it) and shows the rosrun form; setCommand() makes it run
 * and show exactly @p program (tests).
 */
class RunControl : public QObject
{
  Q_OBJECT
public:
  RunControl(QPlainTextEdit* output, QLabel* status, QObject* parent = nullptr);
  ~RunControl() override;

  /** @brief Run and show @p program with @p prefix_args before the calibrate arguments. */
  void setCommand(const QString& program, const QStringList& prefix_args);
  /** @brief The program and prefix as shown in the command line. */
  QString displayProgram() const { return program_; }
  QStringList displayPrefix() const { return prefix_args_; }

  bool running() const { return process_ != nullptr; }
  /** @brief Start calibrate with @p args; @p shown is the command line echoed into the output. */
  void start(const QStringList& args, const QString& shown);
  /** @brief Ask the run to stop (it is killed if it has not ended a few seconds later). */
  void stop();
  /** @brief True when the last run ended because stop() was asked. */
  bool stopRequested() const { return stop_requested_; }

  /** @brief Show @p text in the run status line (red when @p error; amber when also @p warning). */
  void setStatus(const QString& text, bool error = false, bool warning = false);

Q_SIGNALS:
  /** @brief The run state changed (started, failed to start, ended). */
  void runningChanged(bool running);
  /** @brief calibrate could not be started (the status line says why). */
  void startFailed();
  /**
   * @brief The run ended (after its last output); the results file can be read now.
   * @param exit_code calibrate's exit code (0 converged, 3 converged with outliers, 130 stopped, …), -1 when it crashed
   */
  void finished(int exit_code, double seconds);

private:
  void onOutput();
  void onFinished(int exit_code, QProcess::ExitStatus status);

  QPlainTextEdit* output_;
  QLabel* status_;
  QString program_ = QStringLiteral("rosrun");
  QStringList prefix_args_{ QStringLiteral("atom_rviz_calibration"), QStringLiteral("calibrate") };
  bool custom_command_ = false;
  QPointer<QProcess> process_;
  bool stop_requested_ = false;
  QElapsedTimer clock_;
};

}  // namespace atom_rviz_calibration
