#pragma once
// Private to the backends: bus::Participant once for both vendors. A vendor supplies its
// Core (the middleware participant, built from BusOptions, shared by its endpoints so that
// it outlives them) and its writer / reader classes (endpoints.hpp).
//
//   return std::make_unique<common::Participant<bus::Vendor::X, Core, XWriter, XReader>>(options);

#include <memory>
#include <string>

#include "backends/common/endpoints.hpp"
#include "twistmocap/bus/participant.hpp"

namespace twistmocap::backends::common {

template <bus::Vendor kVendor, class Core, template <class> class VendorWriter,
          template <class> class VendorReader>
class Participant final : public bus::Participant {
 public:
  explicit Participant(const bus::BusOptions& o) : options_(o), core_(std::make_shared<Core>(o)) {}

  bus::Vendor vendor() const override { return kVendor; }
  int domain_id() const override { return options_.domain_id; }
  const std::string& name() const override { return options_.name; }

 protected:
#define TWISTMOCAP_ENDPOINTS(T)                                                                         \
  std::unique_ptr<bus::Writer<bus::T>> create_writer(const bus::WriterOptions& o, bus::TypeTag<bus::T>) \
      override {                                                                                         \
    return std::make_unique<Writer<bus::T, VendorWriter<bus::T>>>(core_, o);                             \
  }                                                                                                      \
  std::unique_ptr<bus::Reader<bus::T>> create_reader(const bus::ReaderOptions<bus::T>& o,               \
                                                     bus::TypeTag<bus::T>) override {                    \
    return std::make_unique<Reader<bus::T, VendorReader<bus::T>>>(core_, o);                             \
  }
  TWISTMOCAP_ENDPOINTS(ImuSample)
  TWISTMOCAP_ENDPOINTS(ImuHubSample)
  TWISTMOCAP_ENDPOINTS(Skeleton)
  TWISTMOCAP_ENDPOINTS(Calibration)
  TWISTMOCAP_ENDPOINTS(Command)
  TWISTMOCAP_ENDPOINTS(Status)
  TWISTMOCAP_ENDPOINTS(ros2::TFMessage)
  TWISTMOCAP_ENDPOINTS(ros2::JointState)
  TWISTMOCAP_ENDPOINTS(ros2::String)
  TWISTMOCAP_ENDPOINTS(ros2::Imu)
#undef TWISTMOCAP_ENDPOINTS

 private:
  bus::BusOptions options_;
  std::shared_ptr<Core> core_;
};

}  // namespace twistmocap::backends::common
