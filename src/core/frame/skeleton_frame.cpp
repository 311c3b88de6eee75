#include "twistmocap/core/frame/skeleton_frame.hpp"

namespace twistmocap {

std::string_view to_string(Validity v) {
  switch (v) {
    case Validity::Measured: return "measured";
    case Validity::InferredFromParent: return "inferred";
    case Validity::Invalid: return "invalid";
  }
  return "?";
}

std::string_view to_string(Reason r) {
  switch (r) {
    case Reason::Ok: return "ok";
    case Reason::NoSensor: return "no sensor on this segment";
    case Reason::NoReading: return "no reading this frame";
    case Reason::NotCalibrated: return "sensor not calibrated";
    case Reason::NonFinite: return "non-finite quaternion";
    case Reason::NonUnit: return "quaternion far from unit norm";
    case Reason::ParentInvalid: return "no sensor and parent invalid";
    case Reason::UnknownSensor: return "unknown sensor id";
    case Reason::DuplicateReading: return "second reading for the same sensor";
  }
  return "?";
}

}  // namespace twistmocap
