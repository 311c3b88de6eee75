// The CSV readers: sensor streams (raw and quaternion, `simulate` / `process` input), the
// skeleton CSV (angles table and full rows, `evaluate` / `export` input) and the generic reader
// under them. The first byte picks the reader, the rest is the file.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "twistmocap/io/csv.hpp"
#include "twistmocap/io/error.hpp"
#include "twistmocap/io/sensor_streams_csv.hpp"
#include "twistmocap/io/skeleton_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace twistmocap;
  if (size == 0) return 0;
  const std::uint8_t which = data[0] % 5;
  std::string text(fuzz::text(data + 1, size - 1));
  try {
    switch (which) {
      case 0: (void)io::parse_raw_csv(std::move(text), "fuzz.csv"); break;
      case 1: (void)io::parse_quaternion_csv(std::move(text), "fuzz.csv"); break;
      case 2: (void)io::parse_skeleton_angles(std::move(text), "fuzz.csv"); break;
      case 3:
        for (const auto& row : io::parse_skeleton_rows(std::move(text), "fuzz.csv"))
          (void)io::skeleton_frame_from_row(row);
        break;
      default: {
        io::CsvReader csv(std::move(text), "fuzz.csv");
        while (csv.next())
          for (std::size_t i = 0; i < csv.columns().size(); ++i) {
            try {
              (void)csv.optional_number(i);
              (void)csv.integer(i);
            } catch (const io::InputError&) {  // one bad field: the record goes on
            }
          }
      }
    }
  } catch (const io::InputError&) {
  }
  return 0;
}
