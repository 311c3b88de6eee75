// BVH files users hand us (CMU, Daz, any exporter): parse_bvh, then what `simulate --bvh` does
// with a clip — dialect detection, the built-in mapping's check, poses and body states.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "twistmocap/io/bvh.hpp"
#include "twistmocap/io/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace twistmocap;
  try {
    const io::BvhClip clip = io::parse_bvh(fuzz::text(data, size), "fuzz.bvh");
    const std::size_t frames = clip.frame_count;
    // First, middle and last frames: enough to reach every channel without O(frames) work.
    for (std::size_t f : {std::size_t{0}, frames / 2, frames == 0 ? 0 : frames - 1}) {
      if (f >= frames) break;
      (void)clip.pose(f);
    }
    (void)clip.rest_pose();
    const auto dialect = io::detect_bvh_dialect(clip);
    if (!dialect) return 0;
    const auto mapping = io::builtin_bvh_mapping(*dialect);
    fuzz::require(mapping.has_value(), "detected dialect has a built-in mapping");
    io::check_mapping(clip, *mapping);
    (void)io::bvh_segment_lengths_m(clip, *mapping);
    if (frames > mapping->skip_frames) (void)io::bvh_body_state(clip, *mapping, mapping->skip_frames);
  } catch (const io::InputError&) {
  }
  return 0;
}
