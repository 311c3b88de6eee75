#pragma once
// A received Skeleton message back into the file row and the core frame, for the consumers that
// analyse what they receive (echo's CSV, the dashboard's range of motion and gait). The message
// carries one validity flag per quantity: valid → Measured, not valid → Invalid.
#include <cstdint>

#include "twistmocap/bus/messages.hpp"
#include "twistmocap/core/frame/skeleton_frame.hpp"
#include "twistmocap/io/skeleton_csv.hpp"

namespace twistmocap::nodes {

/// The row of the skeleton CSV with the stream and twist columns (io/skeleton_csv.hpp).
io::SkeletonCsvRow skeleton_row(const bus::Skeleton& skeleton, std::int64_t receive_ns);

/// The frame the message describes (io::skeleton_frame_from_row of skeleton_row).
SkeletonFrame skeleton_frame(const bus::Skeleton& skeleton);

}  // namespace twistmocap::nodes
