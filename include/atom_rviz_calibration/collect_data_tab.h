#pragma once

#include <QElapsedTimer>
#include <QMap>
#include <QWidget>

#include <array>
#include <memory>

#ifndef Q_MOC_RUN
#include <ros/ros.h>
#include <rviz/config.h>
#include <visualization_msgs/InteractiveMarkerInit.h>
#include <visualization_msgs/InteractiveMarkerUpdate.h>
#endif

#include "atom_rviz_calibration/backend_link.h"
#include "atom_rviz_calibration/panel_types.h"

class QDoubleSpinBox;
class QSlider;
class QTreeWidgetItem;

namespace Ui
{
class CollectDataTab;
}

namespace atom_rviz_calibration
{
/**
 * @brief Collect Data tab: the collections tree, LiDAR seed positioning, Save / Delete Collection.
 *
 * The tree is rebuilt from /collect_data/get_dataset (fetched and parsed on a worker) after every
 * save or delete and on Refresh. LiDAR seed markers of the `data_labeler` interactive-marker
 * server are nudged with POSE_UPDATE feedback and followed through its update topic.
 */
class CollectDataTab : public QWidget
{
  Q_OBJECT
public:
  explicit CollectDataTab(QWidget* parent = nullptr);
  ~CollectDataTab() override;

  /** @brief Create publisher, subscribers and start polling for the back end (call once ROS is up). */
  void initializeRos();

  void save(rviz::Config config) const;
  void load(const rviz::Config& config);

  BackendLink* backend() { return backend_; }
  /** @brief The collection selected in the tree ("" when none). */
  QString selectedCollection() const { return selected_; }
  const DatasetSummary& dataset() const { return dataset_; }

  /** Marker client id used in the feedback this tab publishes. */
  static constexpr const char* kClientId = "/rviz/atom_calibration_panel";

public Q_SLOTS:
  void setConfig(const atom_rviz_calibration::ConfigSummary& summary);
  void onRefreshClicked();

Q_SIGNALS:
  /** @brief The dataset changed: its collections (names in order) and its path when known. */
  void datasetChanged(const QStringList& collections, const QString& dataset_path);
  void settingsChanged();

private Q_SLOTS:
  void onSaveClicked();
  void onDeleteClicked();
  void onTreeSelectionChanged();
  void onSeedSensorChanged();
  void onAvailabilityChanged(bool available);

private:
  struct Seed
  {
    bool known = false;
    double position[3] = { 0, 0, 0 };
    double orientation[4] = { 0, 0, 0, 1 };  // x y z w, kept as the server has it
    QString frame;
  };

  static CallResult computeSave(ServiceClients& clients);
  static CallResult computeDelete(ServiceClients& clients, const std::string& collection);
  static CallResult computeRefresh(ServiceClients& clients);

  void onSaveDone(const CallResult& r);
  void onDeleteDone(const QString& collection, const CallResult& r);
  void onRefreshDone(const CallResult& r);
  void showDataset();
  void onSeedSpinChanged(int axis, double value);
  void onMarkerUpdate(const visualization_msgs::InteractiveMarkerUpdateConstPtr& msg);
  void onMarkerInit(const visualization_msgs::InteractiveMarkerInitConstPtr& msg);
  void applyMarkerPose(const std::string& name, const std::string& frame, const geometry_msgs::Pose& pose);
  void showSeed();
  void updateEnabled();
  void setStatus(const QString& text, bool error = false);

  std::unique_ptr<Ui::CollectDataTab> ui_;
  std::array<QSlider*, 3> sliders_{};
  std::array<QDoubleSpinBox*, 3> spins_{};
  BackendLink* backend_;
  GuiCallbackQueue* queue_ = nullptr;
  ros::NodeHandle nh_;
  ros::Publisher feedback_pub_;
  ros::Subscriber update_sub_, init_sub_;
  QVector<SensorInfo> sensors_;
  QMap<QString, Seed> seeds_;
  DatasetSummary dataset_;
  QString selected_;
  QString pending_seed_sensor_;
  QElapsedTimer since_publish_;
  bool ros_ready_ = false;
  bool busy_ = false;
};

}  // namespace atom_rviz_calibration
