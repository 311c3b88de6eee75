// The only file that knows both backends exist.
#include "twistmocap/bus/error.hpp"
#include "twistmocap/bus/participant.hpp"

#include "backends/cyclone/factory.hpp"
#include "backends/fastdds/factory.hpp"

namespace twistmocap::bus {

std::unique_ptr<Participant> make_participant(const BusOptions& options) {
  validate(options);
  const Vendor vendor = options.vendor ? *options.vendor : default_vendor();
  switch (vendor) {
    case Vendor::FastDds: return backends::make_fastdds_participant(options);
    case Vendor::Cyclone: return backends::make_cyclone_participant(options);
  }
  throw BusError("unknown DDS vendor");
}

}  // namespace twistmocap::bus
