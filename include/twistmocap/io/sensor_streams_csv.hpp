#pragma once
// Sensor streams as CSV (docs/file-formats.md): all sensors in one file, one sample per line,
// sorted by time, then sensor id.
//   raw.csv:          t_ns,sensor_id,gx_rad_s,gy_rad_s,gz_rad_s,ax_m_s2,ay_m_s2,az_m_s2,mx_uT,my_uT,mz_uT
//                     (mx/my/mz may be empty: no magnetometer → 6D filter update)
//   quaternions.csv:  t_ns,sensor_id,qw,qx,qy,qz   (earth_R_sensor, order w,x,y,z)

#include <string>
#include <string_view>
#include <vector>

#include "twistmocap/core/pipeline/offline_pipeline.hpp"

namespace twistmocap::io {

enum class StreamKind { Raw, Quaternion };

inline constexpr std::string_view kRawCsvHeader =
    "t_ns,sensor_id,gx_rad_s,gy_rad_s,gz_rad_s,ax_m_s2,ay_m_s2,az_m_s2,mx_uT,my_uT,mz_uT";
inline constexpr std::string_view kQuaternionCsvHeader = "t_ns,sensor_id,qw,qx,qy,qz";

/// The text of the file: header, then every sample of every stream merged by (t_ns, sensor_id).
std::string format_raw_csv(const std::vector<RawStream>& streams);
std::string format_quaternion_csv(const std::vector<QuaternionStream>& streams);

/// Parses the text into one stream per sensor (ascending sensor id). Extra columns are ignored;
/// columns may come in any order. Throws InputError("<source>:<line>", ...) for a missing column,
/// a field that is not a number, a sensor id outside [0, 2³²−1], a sample whose stamp is not after
/// the previous sample of the same sensor, or a file without samples.
std::vector<RawStream> parse_raw_csv(std::string text, const std::string& source);
std::vector<QuaternionStream> parse_quaternion_csv(std::string text, const std::string& source);
std::vector<RawStream> read_raw_csv(const std::string& path);
std::vector<QuaternionStream> read_quaternion_csv(const std::string& path);

/// Which kind of stream file this is, from its header line (InputError when neither).
StreamKind detect_stream_kind(const std::string& path);

}  // namespace twistmocap::io
