#pragma once

#include <QObject>
#include <QString>
#include <QStringList>

#ifndef Q_MOC_RUN
#include <ros/ros.h>

#include <atom_rviz_calibration/Coverage.h>
#endif

class QGridLayout;
class QGroupBox;
class QLabel;

namespace atom_rviz_calibration
{
class GuiCallbackQueue;

/**
 * @brief What the saved collections still leave weak: collect_data's `/collect_data/coverage`
 * (Coverage, latched, after every save / delete) as one 0–100 % bar per sensor and degree of
 * freedom (x y z roll pitch yaw; the tooltip gives σ and the target σ), the hint for the weakest
 * and the node's one-line message.
 *
 * Bars are red below 50 %, amber below 100 %, green at 100 %. Each camera's coverage image
 * (`/collect_data/coverage/<camera>/image`) is an RViz image display of the layout.
 */
class CoverageView : public QObject
{
  Q_OBJECT
public:
  static constexpr const char* kTopic = "/collect_data/coverage";

  /** @param group the (empty) group box the view fills */
  explicit CoverageView(QGroupBox* group, QObject* parent = nullptr);

  /** @brief Subscribe (call once ROS is up). */
  void initializeRos();
  /** @brief Show @p msg (the subscriber calls this; tests may too). */
  void apply(const Coverage& msg);

  bool received() const { return received_; }
  /** @brief Every DOF of every sensor reaches its target (false until a message says so). */
  bool sufficient() const { return sufficient_; }
  /** @brief The percentage shown for @p sensor's DOF @p dof (0 x … 5 yaw); -1 when not shown. */
  int percent(const QString& sensor, int dof) const;
  /** @brief One line for the Calibrate button's tooltip ("" until a message arrived). */
  const QString& summary() const { return summary_; }

Q_SIGNALS:
  /** @brief Coverage became (or stopped being) sufficient; also after the first message. */
  void coverageSufficient(bool sufficient);

private:
  void onMessage(const CoverageConstPtr& msg);
  void rebuild(const QStringList& sensors);

  QGroupBox* group_;
  QGridLayout* grid_;
  QLabel* hint_;
  QLabel* message_;
  GuiCallbackQueue* queue_ = nullptr;
  ros::NodeHandle nh_;
  ros::Subscriber sub_;
  QStringList sensors_;
  QString summary_;
  bool received_ = false;
  bool sufficient_ = false;
};

/** @brief "2.1 mm" / "0.35°" for a σ in m (@p dof < 3) or rad; "unobservable" for NaN. */
QString sigmaText(double sigma, int dof);

}  // namespace atom_rviz_calibration
