#pragma once
// Vendor IMU exports in (docs/file-formats.md, "Vendor recordings in"): Xsens MT Manager .txt,
// Xsens DOT .csv, APDM Opal .csv and OpenSense .sto orientation tables. Each file becomes named
// sensors with orientation samples (earth_R_sensor in a z-up earth frame, the offline pipeline's
// QuaternionStream) and, where the file has Acc/Gyr(/Mag), raw samples (RawStream). Sensor ids
// are left 0: a vendor map (vendor_map_yaml.hpp) says which sensor is which segment.
// Unknown columns are ignored; malformed input throws InputError("file:line", ...).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "twistmocap/core/pipeline/sensor_streams.hpp"

namespace twistmocap::io {

enum class VendorFormat : std::uint8_t { XsensMt, XsensDot, Apdm, OpenSenseSto };
std::string_view name(VendorFormat f);

/// The earth frame of an OpenSense .sto. ZUp: as OpenSense's own Xsens/APDM readers write it —
/// the vendor's earth frame, z up (OpenSense turns it into OpenSim's y-up ground only later, by
/// its sensor_to_opensim_rotations); the shared sample is of this kind. YUp: already in
/// OpenSim's ground (y up, e.g. after that rotation): turned back by Rx(+90°).
enum class StoFrame : std::uint8_t { ZUp, YUp };

struct VendorReadOptions {
  StoFrame sto_frame = StoFrame::ZUp;
};

/// One sensor of a vendor file.
struct VendorSensor {
  /// Xsens MT: the device id (last '_' part of the file name, e.g. 00B421AF); Xsens DOT: the
  /// DeviceTag; APDM: the sensor label (e.g. "Upper"); OpenSense: the column (e.g. pelvis_imu).
  std::string name;
  std::string file;  ///< path it was read from (source name for parse_*)
  std::optional<QuaternionStream> orientation;  ///< earth_R_sensor, earth z up; sensor id 0
  std::optional<RawStream> raw;                 ///< Acc/Gyr (+Mag) in the sensor frame; sensor id 0
};

struct VendorRecording {
  VendorFormat format = VendorFormat::XsensMt;
  std::vector<VendorSensor> sensors;
  double rate_hz = 0.0;      ///< from the header; 0 when it gives none
  std::string time_source;   ///< what the stamps were made from, in words
  std::vector<std::string> notes;  ///< things worth telling the user (ignored columns, gaps, ...)
};

/// The format from the file's first lines; nullopt when it is none of the four.
std::optional<VendorFormat> detect_vendor_format(std::string_view text);

/// Parsers. `source` names the file in errors ("source:line"). Throw InputError for a missing
/// header, a field that is not a number, a row with too few fields for the columns it needs,
/// an orientation that is not a rotation (|q| or the matrix off by > 5 %), stamps that do not
/// increase, or a file without samples.
VendorRecording parse_xsens_mt(std::string_view text, const std::string& source);
VendorRecording parse_xsens_dot(std::string_view text, const std::string& source);
VendorRecording parse_apdm_csv(std::string_view text, const std::string& source);
VendorRecording parse_opensense_sto(std::string_view text, const std::string& source,
                                    StoFrame frame = StoFrame::ZUp);

/// detect_vendor_format, then the matching parser (InputError when the format is unknown).
VendorRecording parse_vendor(std::string_view text, const std::string& source, const VendorReadOptions& options = {});
VendorRecording read_vendor_file(const std::string& path, const VendorReadOptions& options = {});
/// Only the first lines of the file are read.
std::optional<VendorFormat> detect_vendor_file(const std::string& path);

}  // namespace twistmocap::io
