#pragma once

#include <QElapsedTimer>
#include <QJsonObject>
#include <QObject>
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
 * @brief The program that runs tool @p tool of this package: the environment variable
 * @p env_override when set (a path to an executable; tests), else what rosrun would run, else
 * rosrun itself (then @p prefix_args is set to {package, tool}).
 */
QString resolveTool(const QString& tool, const char* env_override, QStringList* prefix_args);

/**
 * @brief Runs one of the Python core's command-line tools as a child process (argument list,
 * never a shell) and hands its one-JSON-object stdout to a callback on the GUI thread.
 *
 * One request at a time: start() refuses while a previous one runs. Nothing here waits on the
 * GUI thread.
 */
class JsonToolClient : public QObject
{
  Q_OBJECT
public:
  using Done = std::function<void(const QJsonObject& reply)>;

  /** @param tool executable name in this package; @param env_override variable that overrides it */
  JsonToolClient(const QString& tool, const char* env_override, QObject* parent = nullptr);
  ~JsonToolClient() override;

  /** @brief Use @p program with @p prefix_args before the sub-command (e.g. "rosrun", {pkg, tool}). */
  void setCommand(const QString& program, const QStringList& prefix_args);
  /** @brief Use the same program as @p other. */
  void copyCommandFrom(const JsonToolClient& other) { setCommand(other.program_, other.prefix_args_); }

  /** @brief The program and prefix arguments in use (for messages). */
  QString commandDescription() const;

  /**
   * @brief Run `<tool> <args...>`, writing @p stdin_data to its stdin.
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
  QElapsedTimer clock_;  // since start() (debug log: how long each request takes)
  QString request_;
};

/**
 * @brief `config_tool` (find / load / save / schema); the environment variable
 * ATOM_CONFIG_TOOL overrides the program (tests).
 */
class ConfigToolClient : public JsonToolClient
{
  Q_OBJECT
public:
  explicit ConfigToolClient(QObject* parent = nullptr)
    : JsonToolClient(QStringLiteral("config_tool"), "ATOM_CONFIG_TOOL", parent)
  {
  }
};

}  // namespace atom_rviz_calibration
