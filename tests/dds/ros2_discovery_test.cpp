// What ROS 2 tools see of our ROS endpoints in discovery: topic name, the DDS type name
// (pkg::msg::dds_::Type_) and USER_DATA "typehash=RIHS01_…;" exactly as rmw (Jazzy) writes
// it. Read back with Cyclone's builtin topics (DCPSPublication / DCPSSubscription): a Fast DDS
// participant's endpoints arrive through real SPDP/SEDP on loopback; the Cyclone endpoints
// are in the observer's own domain (their wire names are then proven by the cross-vendor
// matches of dds_ros2_wire_test).

#include <dds/dds.h>
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "dds_test_support.hpp"

namespace twistmocap::bus::test {
namespace {

struct Seen {
  std::string type_name;
  std::string user_data;
};

/// Endpoints announced on the domain, by topic name, from one builtin topic.
class BuiltinObserver {
 public:
  BuiltinObserver(dds_entity_t participant, dds_entity_t builtin_topic)
      : reader_(dds_create_reader(participant, builtin_topic, nullptr, nullptr)),
        waitset_(dds_create_waitset(participant)) {
    condition_ = dds_create_readcondition(reader_, DDS_ANY_STATE);
    dds_waitset_attach(waitset_, condition_, 0);
  }
  ~BuiltinObserver() {
    dds_delete(waitset_);
    dds_delete(reader_);  // also its read condition
  }
  BuiltinObserver(const BuiltinObserver&) = delete;
  BuiltinObserver& operator=(const BuiltinObserver&) = delete;

  bool valid() const { return reader_ > 0 && waitset_ > 0 && condition_ > 0; }

  /// Waits until every name in `topics` was announced; false on timeout.
  bool wait_for(const std::vector<std::string>& topics, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      take();
      bool all = true;
      for (const auto& t : topics) all = all && seen_.count(t) != 0;
      if (all) return true;
      const auto left = end - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) return false;
      dds_waitset_wait(waitset_, nullptr, 0, std::chrono::duration_cast<std::chrono::nanoseconds>(left).count());
    }
  }
  const Seen& at(const std::string& topic) const { return seen_.at(topic); }

 private:
  void take() {
    constexpr std::size_t kBatch = 16;
    for (;;) {
      void* samples[kBatch] = {};
      dds_sample_info_t infos[kBatch];
      const dds_return_t n = dds_take(reader_, samples, infos, kBatch, kBatch);
      if (n <= 0) return;
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
        Seen s;
        s.type_name = e->type_name;
        void* data = nullptr;
        std::size_t size = 0;
        if (dds_qget_userdata(e->qos, &data, &size) && data != nullptr) {
          s.user_data.assign(static_cast<const char*>(data), size);
          dds_free(data);
        }
        seen_[e->topic_name] = s;
      }
      dds_return_loan(reader_, samples, n);
    }
  }

  dds_entity_t reader_;
  dds_entity_t waitset_;
  dds_entity_t condition_ = 0;
  std::map<std::string, Seen> seen_;
};

/// One writer and one reader per ROS type, on `<prefix>/…` topics, and what each must show.
struct RosEndpoints {
  std::unique_ptr<Writer<ros2::TFMessage>> tf, tf_static;
  std::unique_ptr<Writer<ros2::JointState>> joint_states;
  std::unique_ptr<Writer<ros2::String>> robot_description;
  std::unique_ptr<Writer<ros2::Imu>> imu;
  std::unique_ptr<Reader<ros2::TFMessage>> tf_reader;
  std::unique_ptr<Reader<ros2::JointState>> joint_states_reader;
  std::unique_ptr<Reader<ros2::String>> robot_description_reader;
  std::unique_ptr<Reader<ros2::Imu>> imu_reader;
  /// topic -> the ROS topic whose type it carries
  std::map<std::string, Topic> writers, readers;

  RosEndpoints(Participant& p, const std::string& prefix) {
    auto topic = [&](const std::string& rest) { return "rt/" + prefix + "/" + rest; };
    WriterOptions o;
    o.topic_name = topic("tf");
    tf = p.make_writer<ros2::TFMessage>(o);
    writers[o.topic_name] = Topic::Ros2Tf;
    o.topic_name = topic("tf_static");
    o.qos = QosProfile::Ros2TfStatic;
    tf_static = p.make_writer<ros2::TFMessage>(o);
    writers[o.topic_name] = Topic::Ros2TfStatic;
    o.qos.reset();
    o.topic_name = topic("subject1/joint_states");
    joint_states = p.make_writer<ros2::JointState>(o);
    writers[o.topic_name] = Topic::Ros2JointStates;
    o.topic_name = topic("subject1/robot_description");
    robot_description = p.make_writer<ros2::String>(o);
    writers[o.topic_name] = Topic::Ros2RobotDescription;
    o.topic_name = topic("imu/data");
    imu = p.make_writer<ros2::Imu>(o);
    writers[o.topic_name] = Topic::Ros2Imu;

    tf_reader = p.make_reader<ros2::TFMessage>(reader_options<ros2::TFMessage>(topic("tf_in")));
    readers[topic("tf_in")] = Topic::Ros2Tf;
    joint_states_reader = p.make_reader<ros2::JointState>(reader_options<ros2::JointState>(topic("joint_states_in")));
    readers[topic("joint_states_in")] = Topic::Ros2JointStates;
    robot_description_reader = p.make_reader<ros2::String>(reader_options<ros2::String>(topic("robot_description_in")));
    readers[topic("robot_description_in")] = Topic::Ros2RobotDescription;
    imu_reader = p.make_reader<ros2::Imu>(reader_options<ros2::Imu>(topic("imu_in")));
    readers[topic("imu_in")] = Topic::Ros2Imu;
  }
};

std::vector<std::string> names(const std::map<std::string, Topic>& m) {
  std::vector<std::string> v;
  for (const auto& [n, t] : m) v.push_back(n);
  return v;
}

/// What rmw (Jazzy) announces per type, written out here (../shared/ros2/type_hashes_jazzy.json),
/// independent of topics.cpp: the type name, and USER_DATA with no terminating NUL.
struct RosAnnouncement {
  const char* type_name;
  const char* user_data;
};
const std::map<Topic, RosAnnouncement> kRos = {
    {Topic::Ros2Tf,
     {"tf2_msgs::msg::dds_::TFMessage_",
      "typehash=RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087;"}},
    {Topic::Ros2TfStatic,
     {"tf2_msgs::msg::dds_::TFMessage_",
      "typehash=RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087;"}},
    {Topic::Ros2JointStates,
     {"sensor_msgs::msg::dds_::JointState_",
      "typehash=RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e;"}},
    {Topic::Ros2RobotDescription,
     {"std_msgs::msg::dds_::String_",
      "typehash=RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18;"}},
    {Topic::Ros2Imu,
     {"sensor_msgs::msg::dds_::Imu_",
      "typehash=RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b;"}},
};

void expect_ros_announcements(const BuiltinObserver& seen, const std::map<std::string, Topic>& endpoints) {
  for (const auto& [topic, ros] : endpoints) {
    SCOPED_TRACE(topic);
    EXPECT_EQ(seen.at(topic).type_name, kRos.at(ros).type_name);
    EXPECT_EQ(seen.at(topic).user_data, kRos.at(ros).user_data);
  }
}

TEST(Ros2Discovery, EndpointsAnnounceRosTypeNamesAndTypeHashes) {
  // The bus participant creates the loopback-only Cyclone domain first: the observer's raw
  // participant then joins that domain instead of creating one with Cyclone's defaults.
  auto cyclone = make_participant(loopback(Vendor::Cyclone, "ros2_cyclone"));
  const dds_entity_t observer = dds_create_participant(kDomain, nullptr, nullptr);
  ASSERT_GT(observer, 0);
  {
    BuiltinObserver publications(observer, DDS_BUILTIN_TOPIC_DCPSPUBLICATION);
    BuiltinObserver subscriptions(observer, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION);
    ASSERT_TRUE(publications.valid() && subscriptions.valid());

    auto fast = make_participant(loopback(Vendor::FastDds, "ros2_fast"));
    const std::string prefix = unique_topic("ros2_discovery");
    RosEndpoints fast_endpoints(*fast, prefix + "/fast");
    RosEndpoints cyclone_endpoints(*cyclone, prefix + "/cyclone");

    for (const auto* e : {&fast_endpoints, &cyclone_endpoints}) {
      ASSERT_TRUE(publications.wait_for(names(e->writers), kTimeout));
      ASSERT_TRUE(subscriptions.wait_for(names(e->readers), kTimeout));
      expect_ros_announcements(publications, e->writers);
      expect_ros_announcements(subscriptions, e->readers);
    }
  }
  dds_delete(observer);
}

}  // namespace
}  // namespace twistmocap::bus::test
