// subscribe_skeleton: a minimal dashboard on the neutral bus. Joins the DDS domain (either
// vendor, loopback discovery), subscribes the skeletons a fusion participant publishes and
// prints, per skeleton, its subject, frame and a few clinical joint angles. Stops after --count
// skeletons (exit 0) or when --timeout passes first (exit 1).
//
//   twistmocap fusion &  twistmocap imu &  subscribe_skeleton --count 100
//
// usage: subscribe_skeleton [--dds fastdds|cyclone] [--domain N] [--count N] [--timeout S]
//                           [--subject ID] [--reliable]

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "twistmocap/bus/error.hpp"
#include "twistmocap/bus/participant.hpp"
#include "twistmocap/core/body/segment.hpp"  // JointId, index()
#include "twistmocap/nodes/echo_node.hpp"   // to_string(FusionState)

using namespace twistmocap;

namespace {

struct Options {
  bus::BusOptions bus;  ///< discovery: Localhost (loopback only) by default
  long count = 10;
  double timeout_s = 30.0;
  std::optional<std::uint32_t> subject;
  bool reliable = false;
};

Options parse(int argc, char** argv) {
  Options o;
  o.bus.name = "subscribe_skeleton";
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--reliable") {
      o.reliable = true;
      continue;
    }
    if (i + 1 >= argc) throw std::invalid_argument(std::string(a) + " needs a value (or is unknown)");
    const char* v = argv[++i];
    if (a == "--dds") o.bus.vendor = bus::parse_vendor(v);
    else if (a == "--domain") o.bus.domain_id = std::stoi(v);
    else if (a == "--count") o.count = std::stol(v);
    else if (a == "--timeout") o.timeout_s = std::stod(v);
    else if (a == "--subject") o.subject = static_cast<std::uint32_t>(std::stoul(v));
    else throw std::invalid_argument("unknown option " + std::string(a));
  }
  bus::validate(o.bus);
  return o;
}

/// "  knee flexion L 12.3 R 4.5": the first ISB angle of a left/right joint pair ("--": not valid).
std::string pair(const bus::Skeleton& k, const char* label, JointId left, JointId right) {
  char b[64];
  std::string out = std::string("  ") + label + " L";
  for (const JointId j : {left, right}) {
    const bus::JointState& s = k.joints[index(j)];
    if (s.isb_valid) std::snprintf(b, sizeof b, " %.1f", s.isb_first_deg);
    else std::snprintf(b, sizeof b, " --");
    out += b;
    if (j == left) out += " R";
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    o = parse(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "subscribe_skeleton: %s\n", e.what());
    return 2;
  }

  // The middleware calls on_sample on its own thread: only enqueue there, print here.
  std::mutex m;
  std::condition_variable cv;
  std::deque<bus::Skeleton> queue;
  try {
    const auto participant = bus::make_participant(o.bus);
    bus::ReaderOptions<bus::Skeleton> ro;
    ro.qos = o.reliable ? bus::QosProfile::SkeletonReliable : bus::QosProfile::SkeletonBestEffort;
    ro.on_sample = [&](const bus::Skeleton& s) {
      {
        std::lock_guard lock(m);
        queue.push_back(s);
      }
      cv.notify_one();
    };
    const auto reader = participant->make_reader<bus::Skeleton>(ro);
    std::printf("subscribed to %s on domain %d (%s)\n", reader->topic_name().c_str(), participant->domain_id(),
                std::string(bus::name(participant->vendor())).c_str());
    std::fflush(stdout);

    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.timeout_s);
    long received = 0;
    while (received < o.count) {
      std::unique_lock lock(m);
      if (!cv.wait_until(lock, deadline, [&] { return !queue.empty(); })) break;
      const bus::Skeleton k = queue.front();
      queue.pop_front();
      lock.unlock();
      if (o.subject && k.subject_id != *o.subject) continue;
      ++received;
      std::printf("subject %u frame %llu state %s%s%s%s\n", k.subject_id, static_cast<unsigned long long>(k.frame_sequence),
                  nodes::to_string(k.fusion_state), pair(k, "knee flexion", JointId::LeftKnee, JointId::RightKnee).c_str(),
                  pair(k, "hip flexion", JointId::LeftHip, JointId::RightHip).c_str(),
                  pair(k, "elbow flexion", JointId::LeftElbow, JointId::RightElbow).c_str());
    }
    if (received < o.count) {
      std::printf("timeout after %g s: %ld of %ld skeletons\n", o.timeout_s, received, o.count);
      return 1;
    }
    std::printf("received %ld skeletons\n", received);
    return 0;
  } catch (const bus::BusError& e) {
    std::fprintf(stderr, "subscribe_skeleton: %s\n", e.what());
    return 1;
  }
}
