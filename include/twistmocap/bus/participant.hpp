#pragma once
// A DDS domain participant of either vendor, behind one interface. Nodes receive a
// Participant& and never learn which vendor serves it.
//
//   auto participant = bus::make_participant(options);           // throws BusError
//   auto writer = participant->make_writer<bus::ImuSample>();     // QoS from the table
//   bus::ReaderOptions<bus::Skeleton> ro;                        // (designated initializers
//   ro.qos = bus::QosProfile::SkeletonBestEffort;                 //  that omit fields warn
//   ro.on_sample = [&](const bus::Skeleton& s) { enqueue(s); };   //  under -Wextra)
//   auto reader = participant->make_reader<bus::Skeleton>(ro);
//
// Lifetime: writers and readers keep their participant's vendor entities alive, so any
// destruction order is safe; destroying everything in reverse order of creation is normal.

#include <memory>

#include "twistmocap/bus/endpoint.hpp"
#include "twistmocap/bus/messages.hpp"
#include "twistmocap/bus/options.hpp"
#include "twistmocap/bus/ros2_messages.hpp"
#include "twistmocap/bus/topics.hpp"

namespace twistmocap::bus {

template <class T>
struct TypeTag {};

class Participant {
 public:
  virtual ~Participant() = default;
  Participant() = default;
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  virtual Vendor vendor() const = 0;
  virtual int domain_id() const = 0;
  virtual const std::string& name() const = 0;

  /// T is one of ImuSample, ImuHubSample, Skeleton, Calibration, Command, Status, or a ROS 2 type
  /// (ros2::TFMessage, ros2::JointState, ros2::String, ros2::Imu). Throws BusError.
  template <class T>
  std::unique_ptr<Writer<T>> make_writer(const WriterOptions& options = {}) {
    return create_writer(options, TypeTag<T>{});
  }
  template <class T>
  std::unique_ptr<Reader<T>> make_reader(const ReaderOptions<T>& options = {}) {
    return create_reader(options, TypeTag<T>{});
  }

 protected:
  virtual std::unique_ptr<Writer<ImuSample>> create_writer(const WriterOptions&, TypeTag<ImuSample>) = 0;
  virtual std::unique_ptr<Writer<ImuHubSample>> create_writer(const WriterOptions&, TypeTag<ImuHubSample>) = 0;
  virtual std::unique_ptr<Writer<Skeleton>> create_writer(const WriterOptions&, TypeTag<Skeleton>) = 0;
  virtual std::unique_ptr<Writer<Calibration>> create_writer(const WriterOptions&, TypeTag<Calibration>) = 0;
  virtual std::unique_ptr<Writer<Command>> create_writer(const WriterOptions&, TypeTag<Command>) = 0;
  virtual std::unique_ptr<Writer<Status>> create_writer(const WriterOptions&, TypeTag<Status>) = 0;
  virtual std::unique_ptr<Reader<ImuSample>> create_reader(const ReaderOptions<ImuSample>&, TypeTag<ImuSample>) = 0;
  virtual std::unique_ptr<Reader<ImuHubSample>> create_reader(const ReaderOptions<ImuHubSample>&,
                                                              TypeTag<ImuHubSample>) = 0;
  virtual std::unique_ptr<Reader<Skeleton>> create_reader(const ReaderOptions<Skeleton>&, TypeTag<Skeleton>) = 0;
  virtual std::unique_ptr<Reader<Calibration>> create_reader(const ReaderOptions<Calibration>&, TypeTag<Calibration>) = 0;
  virtual std::unique_ptr<Reader<Command>> create_reader(const ReaderOptions<Command>&, TypeTag<Command>) = 0;
  virtual std::unique_ptr<Reader<Status>> create_reader(const ReaderOptions<Status>&, TypeTag<Status>) = 0;
  virtual std::unique_ptr<Writer<ros2::TFMessage>> create_writer(const WriterOptions&, TypeTag<ros2::TFMessage>) = 0;
  virtual std::unique_ptr<Writer<ros2::JointState>> create_writer(const WriterOptions&, TypeTag<ros2::JointState>) = 0;
  virtual std::unique_ptr<Writer<ros2::String>> create_writer(const WriterOptions&, TypeTag<ros2::String>) = 0;
  virtual std::unique_ptr<Writer<ros2::Imu>> create_writer(const WriterOptions&, TypeTag<ros2::Imu>) = 0;
  virtual std::unique_ptr<Reader<ros2::TFMessage>> create_reader(const ReaderOptions<ros2::TFMessage>&,
                                                                 TypeTag<ros2::TFMessage>) = 0;
  virtual std::unique_ptr<Reader<ros2::JointState>> create_reader(const ReaderOptions<ros2::JointState>&,
                                                                  TypeTag<ros2::JointState>) = 0;
  virtual std::unique_ptr<Reader<ros2::String>> create_reader(const ReaderOptions<ros2::String>&,
                                                              TypeTag<ros2::String>) = 0;
  virtual std::unique_ptr<Reader<ros2::Imu>> create_reader(const ReaderOptions<ros2::Imu>&, TypeTag<ros2::Imu>) = 0;
};

/// Creates a participant of options.vendor (or default_vendor()) after validate(options).
/// Throws BusError with a one-line reason (bad options, middleware refused).
std::unique_ptr<Participant> make_participant(const BusOptions& options);

}  // namespace twistmocap::bus
