#pragma once

#include <QJsonObject>
#include <QObject>
#include <QPointer>
#include <QProcess>
#include <QStringList>

#include <functional>

namespace atom_rviz_calibration
{
/**
 * @brief Path of executable @p name of package @p package, as `rosrun` would find it in the
 * devel/install spaces: the first `<prefix>/lib/<package>/<name>` over CMAKE_PREFIX_PATH.
 * @return the path, or an empty string when there is none (callers then fall back to rosrun).
 */
QString findPackageExecutable(const QString& package, const QString& name);

/**
 * @brief Runs the Python core's `config_tool` as a child process (argument list, never a shell)
 * and hands its one-JSON-object stdout to a callback on the GUI thread.
 *
 * By default the command is `<prefix>/lib/atom_rviz_calibration/config_tool ...` (what rosrun
 * would run; rosrun itself when that is not found); the environment variable ATOM_CONFIG_TOOL
 * (a path to an executable) or setCommand() override it (tests).
 * One request at a time: start() refuses while a previous one runs.
 */
class ConfigToolClient : public QObject
{
  Q_OBJECT
public:
  using Done = std::function<void(const QJsonObject& reply)>;

  explicit ConfigToolClient(QObject* parent = nullptr);
  ~ConfigToolClient() override;

  /** @brief Use @p program with @p prefix_args before the sub-command (e.g. "rosrun", {pkg, tool}). */
  void setCommand(const QString& program, const QStringList& prefix_args);

  /** @brief The program and prefix arguments in use (for messages). */
  QString commandDescription() const;

  /**
   * @brief Run `config_tool <args...>`, writing @p stdin_data to its stdin.
   *
   * @p done always runs exactly once, with the tool's JSON object, or with
   * {"ok": false, "error": "..."} when the tool could not start, timed out (@p timeout_ms) or
   * printed no JSON object.
   * @return false (and done is not called) when a request is already running.
   */
  bool start(const QStringList& args, const QByteArray& stdin_data, Done done, int timeout_ms = 20000);

  bool busy() const { return process_ != nullptr; }

private:
  void finish(const QJsonObject& reply);

  QString program_;
  QStringList prefix_args_;
  QProcess* process_ = nullptr;
  Done done_;
};

}  // namespace atom_rviz_calibration
