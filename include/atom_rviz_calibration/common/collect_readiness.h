#pragma once

// collect_data's readiness message (/collect_data/readiness, atom_rviz_calibration/CollectReadiness).
// When the package generates the message the generated type is used; otherwise a wire-compatible
// copy of it (same name, MD5 and definition), so the panel builds and talks to collect_data either way.

#if __has_include(<atom_rviz_calibration/CollectReadiness.h>)
#include <atom_rviz_calibration/CollectReadiness.h>

namespace atom_rviz_calibration
{
using ReadinessMsg = CollectReadiness;
using ReadinessMsgConstPtr = CollectReadinessConstPtr;
}  // namespace atom_rviz_calibration

#else
#include <boost/shared_ptr.hpp>
#include <ros/message_traits.h>
#include <ros/serialization.h>
#include <std_msgs/Header.h>

#include <cstdint>
#include <string>
#include <vector>

namespace atom_rviz_calibration
{
/** @brief collect_data's readiness to save, per sensor (bool[] fields are uint8 as gencpp has them). */
struct ReadinessMsg
{
  std_msgs::Header header;
  std::vector<std::string> sensors;
  std::vector<uint8_t> detected;
  std::vector<uint8_t> still;
  std::vector<uint8_t> fresh;
  std::vector<std::string> reasons;
  uint8_t ready = 0;
  uint8_t auto_save = 0;
  std::string message;
};
using ReadinessMsgConstPtr = boost::shared_ptr<const ReadinessMsg>;
}  // namespace atom_rviz_calibration

namespace ros
{
namespace message_traits
{
template <>
struct IsMessage<atom_rviz_calibration::ReadinessMsg> : TrueType
{
};
template <>
struct HasHeader<atom_rviz_calibration::ReadinessMsg> : TrueType
{
};
template <>
struct MD5Sum<atom_rviz_calibration::ReadinessMsg>
{
  static const char* value() { return "7d11a7099dcb5ee473c7e10143708f9f"; }
  static const char* value(const atom_rviz_calibration::ReadinessMsg&) { return value(); }
};
template <>
struct DataType<atom_rviz_calibration::ReadinessMsg>
{
  static const char* value() { return "atom_rviz_calibration/CollectReadiness"; }
  static const char* value(const atom_rviz_calibration::ReadinessMsg&) { return value(); }
};
template <>
struct Definition<atom_rviz_calibration::ReadinessMsg>
{
  static const char* value()
  {
    return "Header header\nstring[] sensors\nbool[] detected\nbool[] still\nbool[] fresh\nstring[] reasons\n"
           "bool ready\nbool auto_save\nstring message\n"
           "================================================================================\n"
           "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n";
  }
  static const char* value(const atom_rviz_calibration::ReadinessMsg&) { return value(); }
};
}  // namespace message_traits

namespace serialization
{
template <>
struct Serializer<atom_rviz_calibration::ReadinessMsg>
{
  template <typename Stream, typename T>
  inline static void allInOne(Stream& stream, T m)
  {
    stream.next(m.header);
    stream.next(m.sensors);
    stream.next(m.detected);
    stream.next(m.still);
    stream.next(m.fresh);
    stream.next(m.reasons);
    stream.next(m.ready);
    stream.next(m.auto_save);
    stream.next(m.message);
  }
  ROS_DECLARE_ALLINONE_SERIALIZER
};
}  // namespace serialization
}  // namespace ros
#endif
