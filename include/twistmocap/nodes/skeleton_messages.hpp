#pragma once
// A received Skeleton message back into the skeleton CSV's row (echo's --record). The message
// carries one validity flag per quantity: valid → Measured, not valid → Invalid.
#include <cstdint>

#include "twistmocap/bus/messages.hpp"
#include "twistmocap/io/skeleton_csv.hpp"

namespace twistmocap::nodes {

/// The row of the skeleton CSV with the stream and twist columns (io/skeleton_csv.hpp).
io::SkeletonCsvRow skeleton_row(const bus::Skeleton& skeleton, std::int64_t receive_ns);

}  // namespace twistmocap::nodes
