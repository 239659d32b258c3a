#pragma once

#include <QJsonArray>
#include <QJsonObject>
#include <QObject>
#include <QString>
#include <QTimer>

namespace atom_rviz_calibration
{
class ConfigToolClient;

/**
 * @brief Checks the edited config as the user types: a short pause after the last edit, the
 * edits go to `config_tool save --dry-run PATH` (the core validates, nothing is written) and its
 * problems come back through checked().
 *
 * A config_tool without --dry-run is checked through `config_tool save` on a hidden copy beside
 * the file (so relative references resolve as in the file), removed right after; when the folder
 * is not writable there is no live check (unavailable() says so) and Update File still checks.
 * One check runs at a time; edits made during a check start another once it answers.
 */
class LiveCheck : public QObject
{
  Q_OBJECT
public:
  /** Pause after the last edit before a check starts (ms). */
  static constexpr int kDebounceMs = 300;
  enum class Mode
  {
    Unknown,  ///< not asked yet
    DryRun,   ///< config_tool save --dry-run
    Copy,     ///< config_tool save on a hidden copy
    Off       ///< no way to check without writing the file
  };

  explicit LiveCheck(ConfigToolClient* tool, QObject* parent = nullptr);
  ~LiveCheck() override;

  /** @brief The loaded file (a new file forgets pending checks). */
  void setPath(const QString& path);
  /** @brief Check @p changes (flat key -> value) once the user pauses. */
  void schedule(const QJsonObject& changes);
  /** @brief Forget a pending check (e.g. Update File writes the edits now). */
  void cancel();

  Mode mode() const { return mode_; }
  /** @brief True while a check is pending or running. */
  bool busy() const;

Q_SIGNALS:
  /** @brief The core's problems with the file plus the edits ([] when valid). */
  void checked(const QJsonArray& problems);
  /** @brief No live check is possible (why), or one check could not be made. */
  void unavailable(const QString& why);

private:
  void run();
  void onReply(const QJsonObject& reply, int generation, const QString& copy);
  QString copyPath() const;

  ConfigToolClient* tool_;
  QTimer timer_;
  QString path_;
  QJsonObject changes_;
  int generation_ = 0;  // bumped by every schedule(): an older answer is not shown
  bool rerun_ = false;
  Mode mode_ = Mode::Unknown;
};

}  // namespace atom_rviz_calibration
