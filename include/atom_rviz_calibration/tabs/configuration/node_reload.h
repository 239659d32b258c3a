#pragma once

#include <QMap>
#include <QObject>
#include <QString>

class QLabel;

namespace atom_rviz_calibration
{
class BackendLink;

/**
 * @brief After Update File: asks the running nodes to read the saved config again (their
 * `/<node>/reload_config` Trigger services) and says, per node, what happened: reloaded (with
 * the node's answer), must be restarted (the node's reason, or it has no reload service), or not
 * running (it reads the file when it starts). Calls run on workers (BackendLink).
 */
class NodeReload : public QObject
{
  Q_OBJECT
public:
  /** @brief What one node answered. */
  enum class Outcome
  {
    Reloaded,
    MustRestart,  ///< it refused (cannot apply live) or has no reload service
    NotRunning,
    Pending
  };

  explicit NodeReload(QLabel* label, QObject* parent = nullptr);
  ~NodeReload() override;

  /** @brief Ask set_initial_estimate and collect_data to reload (the label follows their answers). */
  void reloadAll();
  /** @brief True while an answer is awaited. */
  bool busy() const;
  /** @brief The last outcome of node @p node ("collect_data" / "set_initial_estimate"). */
  Outcome outcome(const QString& node) const { return outcomes_.value(node, Outcome::Pending); }

Q_SIGNALS:
  /** @brief Every node has answered (or is known not to run). */
  void finished();

private:
  void showAnswers();

  QLabel* label_;
  QMap<QString, BackendLink*> links_;  // node -> its link
  QMap<QString, Outcome> outcomes_;
  QMap<QString, QString> lines_;  // node -> its line (HTML)
};

}  // namespace atom_rviz_calibration
