// Third-party exports: Xsens MT (.txt), Xsens DOT (.csv), APDM (.csv), OpenSense (.sto). The
// first byte picks auto-detection (parse_vendor, what `process --vendor` does) or one parser and
// the .sto frame; the rest is the file. A parsed recording then goes through the sensor
// assignment that `process` applies (map_vendor_sensors, built-in names).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "twistmocap/io/error.hpp"
#include "twistmocap/io/vendor_imu.hpp"
#include "twistmocap/io/vendor_map_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace twistmocap;
  if (size == 0) return 0;
  const std::uint8_t which = data[0] % 6;
  const std::string_view text = fuzz::text(data + 1, size - 1);
  const std::string source = "fuzz_00B421AF.txt";  // an Xsens MT name carries the device id
  try {
    io::VendorRecording r;
    switch (which) {
      case 0: r = io::parse_vendor(text, source); break;
      case 1: r = io::parse_xsens_mt(text, source); break;
      case 2: r = io::parse_xsens_dot(text, source); break;
      case 3: r = io::parse_apdm_csv(text, source); break;
      case 4: r = io::parse_opensense_sto(text, source, io::StoFrame::ZUp); break;
      default: r = io::parse_opensense_sto(text, source, io::StoFrame::YUp); break;
    }
    fuzz::require(!r.sensors.empty(), "a parsed recording has a sensor");
    (void)io::map_vendor_sensors(std::vector<io::VendorRecording>{r}, nullptr);
  } catch (const io::InputError&) {
  }
  return 0;
}
