// Fast DDS 2.9 backend: one DomainParticipant with one Publisher and one Subscriber per
// partition in use (the default one from the start); a DataWriter / DataReader per bus endpoint. QoS comes from bus::qos_spec() only; transports
// and discovery from BusOptions, unless the user's default XML profile sets them
// (docs/dds.md, "Vendor configuration precedence").

#include <netdb.h>
#include <sys/socket.h>
#include <arpa/inet.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <map>
#include <optional>
#include <mutex>
#include <string>
#include <vector>

#include "CalibrationPubSubTypes.h"
#include "CommandPubSubTypes.h"
#include "ImuHubSamplePubSubTypes.h"
#include "ImuSamplePubSubTypes.h"
#include "SkeletonPubSubTypes.h"
#include "StatusPubSubTypes.h"
#include "backends/common/participant.hpp"
#include "backends/fastdds/convert.hpp"
#include "backends/fastdds/convert_ros2.hpp"
#include "sensor_msgs/msg/ImuPubSubTypes.h"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"
#include "std_msgs/msg/StringPubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"
#include "backends/fastdds/factory.hpp"
#include "twistmocap/bus/error.hpp"

namespace twistmocap::backends {

namespace fastdds {
namespace {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
using eprosima::fastrtps::types::ReturnCode_t;
using eprosima::fastrtps::Duration_t;

// Fast DDS probes initial peers at the discovery ports of this many participant indices per
// host. Cyclone and Fast DDS participants on one host share the index space.
constexpr std::uint32_t kPeerIndexRange = 32;

constexpr std::chrono::milliseconds kHeartbeatPeriod{100};

bool ok(const ReturnCode_t& rc) { return rc == ReturnCode_t::RETCODE_OK; }

Duration_t to_duration(std::chrono::nanoseconds ns) {
  const auto s = std::chrono::duration_cast<std::chrono::seconds>(ns);
  return Duration_t(static_cast<std::int32_t>(s.count()),
                         static_cast<std::uint32_t>((ns - s).count()));
}

rtps::Locator_t udp_locator(const std::string& address) {
  rtps::Locator_t loc;
  loc.kind = LOCATOR_KIND_UDPv4;
  rtps::IPLocator::setIPv4(loc, address);
  loc.port = 0;  // 0: Fast DDS fills in the RTPS well-known port (initial peers: a port range)
  return loc;
}

// Fast DDS locators need a numeric address; resolve host names here so a bad peer is one
// clear error rather than a silent discovery failure.
std::string resolve_ipv4(const std::string& host) {
  in_addr a{};
  if (inet_pton(AF_INET, host.c_str(), &a) == 1) return host;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  addrinfo* res = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || res == nullptr)
    throw bus::BusError("cannot resolve peer '" + host + "'");
  char buf[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr, buf, sizeof buf);
  freeaddrinfo(res);
  return buf;
}

constexpr std::uint32_t kSocketReceiveBufferBytes = 4u << 20;

std::shared_ptr<UDPv4TransportDescriptor> udp_transport(const std::string& interface_address) {
  auto udp = std::make_shared<UDPv4TransportDescriptor>();
  if (!interface_address.empty()) udp->interfaceWhiteList.push_back(interface_address);
  udp->maxInitialPeersRange = kPeerIndexRange;
  // The OS default (rmem_default, 212 992 B here: ~100 ms of 10 subjects) overflowed whenever a
  // loaded 2-core host did not schedule the receiver for that long: 0.4 % of best-effort IMU
  // samples lost at 10 subjects, none with 4 MiB (docs/recording.md). The kernel caps it at
  // net.core.rmem_max without an error; Cyclone asks for about 1 MiB by default.
  udp->receiveBufferSize = kSocketReceiveBufferBytes;
  return udp;
}

/// Discovery Server (Fast DDS 2.9): a CLIENT sends its participant announcement only to the
/// servers, which relay the others' to it; endpoints then talk unicast as usual. 2.9 still
/// needs each server's GUID prefix: the well-known one of server id i (the i-th address,
/// ROS_DISCOVERY_SERVER's rule), which `fastdds discovery -i i` and our discovery-server use.
void apply_discovery_server(const bus::BusOptions& o, dds::DomainParticipantQos& qos) {
  auto& builtin = qos.wire_protocol().builtin;
  auto& config = builtin.discovery_config;
  config.m_DiscoveryServers.clear();
  for (std::size_t i = 0; i < o.discovery_servers.size(); ++i) {
    if (o.discovery_servers[i].empty()) continue;                   // no server with this id
    if (o.serve_discovery && o.serve_discovery->id == i) continue;  // itself
    const bus::HostPort hp = bus::parse_host_port(o.discovery_servers[i]);
    eprosima::fastdds::rtps::RemoteServerAttributes server;
    if (!eprosima::fastdds::rtps::get_server_client_default_guidPrefix(static_cast<int>(i), server.guidPrefix))
      throw bus::BusError("Fast DDS: no GUID prefix for discovery server id " + std::to_string(i));
    rtps::Locator_t loc = udp_locator(resolve_ipv4(hp.host));
    loc.port = hp.port;
    server.metatrafficUnicastLocatorList.push_back(loc);
    config.m_DiscoveryServers.push_back(server);
  }
  // Explicit unicast locators (port 0: the well-known ones): with empty lists Fast DDS adds its
  // default multicast locator, and a client joined 239.255.0.1 (seen: IGMP reports in
  // tests/netns/netns_discovery_server.sh) although it never needs multicast.
  const std::string local = o.interface_address.empty() ? "0.0.0.0" : o.interface_address;
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.push_back(udp_locator(local));
  builtin.initialPeersList.clear();
  qos.wire_protocol().default_unicast_locator_list.clear();
  qos.wire_protocol().default_unicast_locator_list.push_back(udp_locator(local));
  qos.wire_protocol().default_multicast_locator_list.clear();
  if (o.serve_discovery) {
    config.discoveryProtocol = rtps::DiscoveryProtocol_t::SERVER;
    if (!eprosima::fastdds::rtps::get_server_client_default_guidPrefix(o.serve_discovery->id,
                                                                       qos.wire_protocol().prefix))
      throw bus::BusError("Fast DDS: no GUID prefix for discovery server id " +
                          std::to_string(o.serve_discovery->id));
    const bus::HostPort hp = bus::parse_host_port(o.serve_discovery->listen);
    rtps::Locator_t loc = udp_locator(hp.host);
    loc.port = hp.port;
    builtin.metatrafficUnicastLocatorList.clear();
    builtin.metatrafficUnicastLocatorList.push_back(loc);
  } else {
    config.discoveryProtocol = rtps::DiscoveryProtocol_t::CLIENT;
  }
}

/// The one function that turns the neutral discovery option into Fast DDS participant QoS.
/// `qos` arrives holding the user's default XML profile (or the library default); transport
/// and discovery settings the user set there are kept.
void apply_discovery(const bus::BusOptions& o, dds::DomainParticipantQos& qos) {
  const dds::DomainParticipantQos library_default;
  const bool user_transport = !(qos.transport() == library_default.transport());
  const bool user_discovery = !(qos.wire_protocol() == library_default.wire_protocol());
  auto& builtin = qos.wire_protocol().builtin;

  switch (o.discovery) {
    case bus::Discovery::Localhost:
      // DDS-NOTES: UDPv4 restricted to 127.0.0.1, builtin transports (and with them shared
      // memory and multicast) off, unicast locators and an initial peer on 127.0.0.1.
      if (!user_transport) {
        qos.transport().user_transports = {udp_transport("127.0.0.1")};
        qos.transport().use_builtin_transports = false;
      }
      if (!user_discovery) {
        builtin.metatrafficUnicastLocatorList.clear();
        builtin.metatrafficMulticastLocatorList.clear();
        builtin.metatrafficUnicastLocatorList.push_back(udp_locator("127.0.0.1"));
        builtin.initialPeersList.clear();
        builtin.initialPeersList.push_back(udp_locator("127.0.0.1"));
        qos.wire_protocol().default_unicast_locator_list.clear();
        qos.wire_protocol().default_unicast_locator_list.push_back(udp_locator("127.0.0.1"));
        qos.wire_protocol().default_multicast_locator_list.clear();
      }
      break;
    case bus::Discovery::Subnet:
      // Standard multicast discovery, on one interface; shared memory off so that network
      // namespaces on one host (same host id) do not try it.
      if (!user_transport) {
        qos.transport().user_transports = {udp_transport(o.interface_address)};
        qos.transport().use_builtin_transports = false;
      }
      break;
    case bus::Discovery::Peers:
      if (!user_transport) {
        qos.transport().user_transports = {udp_transport(o.interface_address)};
        qos.transport().use_builtin_transports = false;
      }
      if (!user_discovery) {
        // A unicast metatraffic locator and no multicast one: no multicast at all.
        const std::string local = o.interface_address.empty() ? "0.0.0.0" : o.interface_address;
        builtin.metatrafficMulticastLocatorList.clear();
        builtin.metatrafficUnicastLocatorList.clear();
        builtin.metatrafficUnicastLocatorList.push_back(udp_locator(local));
        qos.wire_protocol().default_unicast_locator_list.clear();
        qos.wire_protocol().default_unicast_locator_list.push_back(udp_locator(local));
        qos.wire_protocol().default_multicast_locator_list.clear();
        builtin.initialPeersList.clear();
        for (const auto& p : o.peers) builtin.initialPeersList.push_back(udp_locator(resolve_ipv4(p)));
      }
      break;
    case bus::Discovery::Server:
      if (!user_transport) {
        // Shared memory off, as for subnet: namespaces on one host share its host id.
        qos.transport().user_transports = {udp_transport(o.interface_address)};
        qos.transport().use_builtin_transports = false;
      }
      if (!user_discovery) apply_discovery_server(o, qos);
      break;
  }
}

/// DDS-Security (docs/security.md): Fast DDS 2.9's builtin plugins, configured by participant
/// properties; the files as file:// URIs with absolute paths (relative ones were not found).
void apply_security(const bus::BusOptions& o, dds::DomainParticipantQos& qos) {
  if (!o.security_dir) return;
  const bus::SecurityFiles f = bus::security_files(*o.security_dir);
  auto& p = qos.properties().properties();
  auto set = [&](const std::string& name, const std::string& value) { p.emplace_back(name, value); };
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.", access = "dds.sec.access.builtin.Access-Permissions.";
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set(auth + "identity_ca", "file://" + f.identity_ca);
  set(auth + "identity_certificate", "file://" + f.certificate);
  set(auth + "private_key", "file://" + f.private_key);
  if (!f.crl.empty()) set(auth + "identity_crl", "file://" + f.crl);
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set(access + "permissions_ca", "file://" + f.permissions_ca);
  set(access + "governance", "file://" + f.governance);
  set(access + "permissions", "file://" + f.permissions);
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

template <class Qos>
void apply_common(const bus::QosSpec& q, Qos& qos) {
  qos.reliability().kind = q.reliability == bus::Reliability::Reliable
                               ? dds::RELIABLE_RELIABILITY_QOS
                               : dds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = q.durability == bus::Durability::TransientLocal
                              ? dds::TRANSIENT_LOCAL_DURABILITY_QOS
                              : dds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = q.history_depth;
  // Library defaults cap a topic at 10 instances; we have one per sensor of every subject.
  qos.resource_limits().max_instances = 0;  // 0: unlimited
  qos.resource_limits().max_samples = 0;
  qos.resource_limits().max_samples_per_instance = q.history_depth;
  if (q.deadline) qos.deadline().period = to_duration(*q.deadline);
  if (q.liveliness_lease) {
    qos.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
    qos.liveliness().lease_duration = to_duration(*q.liveliness_lease);
    // Assert well inside the lease so one lost announcement does not expire it.
    qos.liveliness().announcement_period = to_duration(*q.liveliness_lease / 3);
  }
  qos.ownership().kind = q.ownership == bus::Ownership::Exclusive ? dds::EXCLUSIVE_OWNERSHIP_QOS
                                                                  : dds::SHARED_OWNERSHIP_QOS;
}

/// Keys ≤ 16 bytes: the instance handle is the big-endian CDR key itself (no MD5), so the key
/// can be read from it — also for dispose notifications and deadline events, which carry no
/// sample. Layout: subject_id (4 bytes BE), then sensor_id (ImuSample only).
bus::InstanceKey key_from_keyhash(const dds::InstanceHandle_t& h) {
  auto be32 = [&](int at) {
    return (std::uint32_t{h.value[at]} << 24) | (std::uint32_t{h.value[at + 1]} << 16) |
           (std::uint32_t{h.value[at + 2]} << 8) | std::uint32_t{h.value[at + 3]};
  };
  return {be32(0), be32(4)};
}

/// Measured: for a dispose/unregister from Cyclone (a DATA message carrying the serialized
/// key), Fast DDS 2.9 uses the serialized key payload — a 4-byte encapsulation header
/// (00 00 = big endian, 00 01 = little endian) followed by the key — as the instance handle,
/// instead of the key hash. Recognise that form so the event still names the right key.
/// key_bytes: 8 for ImuSample and ImuHubSample (two keys), 4 otherwise.
std::optional<bus::InstanceKey> key_from_encapsulated(const dds::InstanceHandle_t& h, int key_bytes) {
  const auto& v = h.value;
  if (!(v[0] == 0 && v[1] <= 1 && v[2] == 0 && v[3] == 0)) return std::nullopt;
  for (int i = 4 + key_bytes; i < 16; ++i)
    if (v[i] != 0) return std::nullopt;
  bool material = false;
  for (int i = key_bytes; i < 4 + key_bytes; ++i) material = material || v[i] != 0;
  // All-zero key material is ambiguous (subject 0 encapsulated vs. subject 0x00000000 /
  // 0x00010000 as key hash); only the little-endian header pattern is taken as encapsulated.
  if (!material && v[1] != 1) return std::nullopt;
  const bool little = v[1] == 1;
  auto u32 = [&](int at) {
    return little ? (std::uint32_t{v[at]} | (std::uint32_t{v[at + 1]} << 8) |
                     (std::uint32_t{v[at + 2]} << 16) | (std::uint32_t{v[at + 3]} << 24))
                  : ((std::uint32_t{v[at]} << 24) | (std::uint32_t{v[at + 1]} << 16) |
                     (std::uint32_t{v[at + 2]} << 8) | std::uint32_t{v[at + 3]});
  };
  return bus::InstanceKey{u32(4), key_bytes == 8 ? u32(8) : 0};
}

/// Instance handle -> key: handles learned from valid samples first (exact), then the
/// Cyclone-dispose form, then the key hash.
class KeyBook {
 public:
  explicit KeyBook(int key_bytes) : key_bytes_(key_bytes) {}
  void learn(const dds::InstanceHandle_t& h, const bus::InstanceKey& k) {
    std::lock_guard lock(mutex_);
    if (known_.size() < 100000) known_.emplace(h, k);
  }
  bus::InstanceKey key(const dds::InstanceHandle_t& h) const {
    {
      std::lock_guard lock(mutex_);
      if (auto it = known_.find(h); it != known_.end()) return it->second;
    }
    if (auto k = key_from_encapsulated(h, key_bytes_)) return *k;
    return key_from_keyhash(h);
  }

 private:
  int key_bytes_;
  mutable std::mutex mutex_;
  std::map<dds::InstanceHandle_t, bus::InstanceKey> known_;
};

/// The generated type and its type support for each bus value.
template <class Bus>
struct WireOf;
#define TWISTMOCAP_FAST_WIRE(T)        \
  template <>                          \
  struct WireOf<bus::T> {              \
    using Wire = msg::T;               \
    using PubSub = msg::T##PubSubType; \
  };
TWISTMOCAP_FAST_WIRE(ImuSample)
TWISTMOCAP_FAST_WIRE(ImuHubSample)
TWISTMOCAP_FAST_WIRE(Skeleton)
TWISTMOCAP_FAST_WIRE(Calibration)
TWISTMOCAP_FAST_WIRE(Command)
TWISTMOCAP_FAST_WIRE(Status)
#undef TWISTMOCAP_FAST_WIRE
#define TWISTMOCAP_FAST_ROS2_WIRE(T, Ns, Type) \
  template <>                                  \
  struct WireOf<bus::ros2::T> {                \
    using Wire = Ns::Type;                     \
    using PubSub = Ns::Type##PubSubType;       \
  };
TWISTMOCAP_FAST_ROS2_WIRE(TFMessage, tf2_msgs::msg::dds_, TFMessage_)
TWISTMOCAP_FAST_ROS2_WIRE(JointState, sensor_msgs::msg::dds_, JointState_)
TWISTMOCAP_FAST_ROS2_WIRE(String, std_msgs::msg::dds_, String_)
TWISTMOCAP_FAST_ROS2_WIRE(Imu, sensor_msgs::msg::dds_, Imu_)
#undef TWISTMOCAP_FAST_ROS2_WIRE

/// What a ROS-facing endpoint does as rmw_fastrtps does: data sharing off, the type hash in
/// USER_DATA.
template <class Qos, class Setup>
void apply_ros2(const Setup& setup, Qos& qos) {
  if (!setup.ros2) return;
  qos.data_sharing().off();
  qos.user_data().data_vec(std::vector<rtps::octet>(setup.user_data.begin(), setup.user_data.end()));
}

/// ROS samples can be large (a URDF, many transforms). Measured (Cyclone trace): a volatile
/// Cyclone 0.10 reader that has just matched takes the first heartbeat it gets as its starting
/// point; the heartbeat Fast DDS 2.9 piggybacks after each fragment then makes it acknowledge
/// and skip a writer's first sample of 3+ fragments (> ~130 KB; 300 KB: lost 3 times of 3).
/// Without piggybacks (periodic heartbeats only, kHeartbeatPeriod) 1 of about 40 such first
/// samples (100 KB - 1 MB) was still lost. Transient-local readers (robot_description,
/// tf_static) were not affected either way.
void apply_ros2_writer(const common::WriterSetup& setup, dds::DataWriterQos& qos) {
  if (setup.ros2) qos.reliable_writer_qos().disable_heartbeat_piggyback = true;
}

/// Owns the participant and the entities shared by all endpoints. Endpoints hold a
/// shared_ptr to it, so it is destroyed after the last of them.
class Core {
 public:
  explicit Core(const bus::BusOptions& o) {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    // Trap (DDS-NOTES): without this call the default XML profile is silently ignored.
    factory->load_profiles();
    dds::DomainParticipantQos qos;
    factory->get_default_participant_qos(qos);
    apply_discovery(o, qos);
    apply_security(o, qos);
    secure_ = o.security_dir.has_value();
    qos.name(o.name);
    participant_ = factory->create_participant(static_cast<dds::DomainId_t>(o.domain_id), qos);
    if (participant_ == nullptr)
      throw bus::BusError("Fast DDS: cannot create a participant on domain " + std::to_string(o.domain_id) +
                          (o.security_dir ? " with security enclave " + *o.security_dir +
                                                " (expired or foreign certificate, or permissions not valid now or "
                                                "not for this domain?)"
                                          : std::string()));
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr) {
      participant_->delete_contained_entities();
      factory->delete_participant(participant_);
      throw bus::BusError("Fast DDS: cannot create publisher/subscriber");
    }
  }

  ~Core() {
    // Reverse order of creation; endpoints (which own writers/readers) are gone already.
    std::lock_guard lock(mutex_);
    for (auto& [name, t] : topics_) participant_->delete_topic(t.topic);
    for (auto& [name, s] : partition_subscribers_) participant_->delete_subscriber(s);
    for (auto& [name, p] : partition_publishers_) participant_->delete_publisher(p);
    participant_->delete_subscriber(subscriber_);
    participant_->delete_publisher(publisher_);
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  Core(const Core&) = delete;
  Core& operator=(const Core&) = delete;

  /// Why an endpoint may be refused: " (not permitted …)" with security, else "".
  std::string refusal_hint() const { return secure_ ? " (not permitted by this identity's permissions?)" : ""; }

  template <class PubSub>
  dds::Topic* acquire_topic(const std::string& name) {
    std::lock_guard lock(mutex_);
    auto it = topics_.find(name);
    if (it != topics_.end()) {
      ++it->second.users;
      return it->second.topic;
    }
    dds::TypeSupport type(new PubSub());
    const std::string type_name = type.get_type_name();
    if (types_.find(type_name) == types_.end()) {
      if (!ok(type.register_type(participant_)))
        throw bus::BusError("Fast DDS: cannot register type " + type_name);
      types_.emplace(type_name, type);
    }
    dds::Topic* topic = participant_->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) throw bus::BusError("Fast DDS: cannot create topic " + name);
    topics_.emplace(name, TopicUse{topic, 1});
    return topic;
  }

  void release_topic(const std::string& name) {
    std::lock_guard lock(mutex_);
    auto it = topics_.find(name);
    if (it == topics_.end() || --it->second.users > 0) return;
    participant_->delete_topic(it->second.topic);
    topics_.erase(it);
  }

  /// The publisher of a partition ("": the default one), created on first use and shared by
  /// the writers of that partition (PARTITION is a publisher/subscriber QoS in DDS).
  dds::Publisher* publisher(const std::string& partition) {
    if (partition.empty()) return publisher_;
    std::lock_guard lock(mutex_);
    auto it = partition_publishers_.find(partition);
    if (it != partition_publishers_.end()) return it->second;
    dds::PublisherQos qos = dds::PUBLISHER_QOS_DEFAULT;
    qos.partition().push_back(partition.c_str());
    dds::Publisher* p = participant_->create_publisher(qos);
    if (p == nullptr) throw bus::BusError("Fast DDS: cannot create a publisher for partition " + partition);
    return partition_publishers_.emplace(partition, p).first->second;
  }
  dds::Subscriber* subscriber(const std::string& partition) {
    if (partition.empty()) return subscriber_;
    std::lock_guard lock(mutex_);
    auto it = partition_subscribers_.find(partition);
    if (it != partition_subscribers_.end()) return it->second;
    dds::SubscriberQos qos = dds::SUBSCRIBER_QOS_DEFAULT;
    qos.partition().push_back(partition.c_str());
    dds::Subscriber* s = participant_->create_subscriber(qos);
    if (s == nullptr) throw bus::BusError("Fast DDS: cannot create a subscriber for partition " + partition);
    return partition_subscribers_.emplace(partition, s).first->second;
  }

 private:
  struct TopicUse {
    dds::Topic* topic;
    int users;
  };
  bool secure_ = false;
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, dds::TypeSupport> types_;
  std::map<std::string, TopicUse> topics_;
  std::map<std::string, dds::Publisher*> partition_publishers_;
  std::map<std::string, dds::Subscriber*> partition_subscribers_;
};

/// The DataWriter of one bus writer (common::Writer holds the neutral part).
template <class Bus>
class FastWriter {
 public:
  using Wire = typename WireOf<Bus>::Wire;

  FastWriter(std::shared_ptr<Core> core, const common::WriterSetup& setup, common::MatchState& match)
      : core_(std::move(core)), topic_name_(setup.topic_name), listener_(match),
        publisher_(core_->publisher(setup.partition)) {
    dds::Topic* topic = core_->acquire_topic<typename WireOf<Bus>::PubSub>(topic_name_);
    dds::DataWriterQos qos = publisher_->get_default_datawriter_qos();
    apply_common(setup.qos, qos);
    qos.ownership_strength().value = static_cast<std::uint32_t>(setup.ownership_strength);
    apply_ros2(setup, qos);
    apply_ros2_writer(setup, qos);
    // Readers acknowledge on a heartbeat, and Fast DDS piggybacks few: with its 3 s default a
    // wait_for_acknowledgments lasts up to 3 s. We take Cyclone's 100 ms, unless the user's
    // profile sets a period.
    auto& heartbeat = qos.reliable_writer_qos().times.heartbeatPeriod;
    if (heartbeat == dds::DataWriterQos().reliable_writer_qos().times.heartbeatPeriod)
      heartbeat = to_duration(kHeartbeatPeriod);
    writer_ = publisher_->create_datawriter(topic, qos, &listener_, dds::StatusMask::publication_matched());
    if (writer_ == nullptr) {
      core_->release_topic(topic_name_);
      throw bus::BusError("Fast DDS: cannot create a writer on " + topic_name_ + core_->refusal_hint());
    }
  }
  ~FastWriter() {
    publisher_->delete_datawriter(writer_);  // stops callbacks before listener_ dies
    core_->release_topic(topic_name_);
  }
  FastWriter(const FastWriter&) = delete;
  FastWriter& operator=(const FastWriter&) = delete;

  bool write(const Bus& sample) {
    Wire w = wire(sample);
    return writer_->write(&w);
  }
  bool dispose(const Bus& keyed) {
    Wire w = wire(keyed);
    return ok(writer_->dispose(&w, dds::HANDLE_NIL));
  }
  bool unregister(const Bus& keyed) {
    Wire w = wire(keyed);
    return ok(writer_->unregister_instance(&w, dds::HANDLE_NIL));
  }
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) {
    return ok(writer_->wait_for_acknowledgments(to_duration(timeout)));
  }

 private:
  static Wire wire(const Bus& b) {
    Wire w;
    to_wire(b, w);
    return w;
  }

  struct Listener : dds::DataWriterListener {
    explicit Listener(common::MatchState& m) : match(m) {}
    void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& s) override {
      match.set(static_cast<std::size_t>(s.current_count));
    }
    common::MatchState& match;
  };

  std::shared_ptr<Core> core_;
  std::string topic_name_;
  Listener listener_;
  dds::Publisher* publisher_;  // owned by core_
  dds::DataWriter* writer_ = nullptr;
};

std::optional<bus::ReaderEventKind> instance_change(dds::InstanceStateKind state) {
  if (state == dds::NOT_ALIVE_DISPOSED_INSTANCE_STATE) return bus::ReaderEventKind::InstanceDisposed;
  if (state == dds::NOT_ALIVE_NO_WRITERS_INSTANCE_STATE) return bus::ReaderEventKind::InstanceNoWriters;
  return std::nullopt;
}

/// The DataReader of one bus reader; its listener feeds common::ReaderState.
template <class Bus>
class FastReader {
 public:
  FastReader(std::shared_ptr<Core> core, const common::ReaderSetup& setup, common::ReaderState<Bus>& state)
      : core_(std::move(core)), topic_name_(setup.topic_name), listener_(state),
        subscriber_(core_->subscriber(setup.partition)) {
    dds::Topic* topic = core_->acquire_topic<typename WireOf<Bus>::PubSub>(topic_name_);
    dds::DataReaderQos qos = subscriber_->get_default_datareader_qos();
    apply_common(setup.qos, qos);
    apply_ros2(setup, qos);
    reader_ = subscriber_->create_datareader(topic, qos, &listener_, dds::StatusMask::all());
    if (reader_ == nullptr) {
      core_->release_topic(topic_name_);
      throw bus::BusError("Fast DDS: cannot create a reader on " + topic_name_ + core_->refusal_hint());
    }
  }
  ~FastReader() {
    subscriber_->delete_datareader(reader_);
    core_->release_topic(topic_name_);
  }
  FastReader(const FastReader&) = delete;
  FastReader& operator=(const FastReader&) = delete;

 private:
  // Runs on Fast DDS's receive threads: convert and hand over, nothing else.
  struct Listener : dds::DataReaderListener {
    explicit Listener(common::ReaderState<Bus>& s) : state(s), keys(common::kHasSensorKey<Bus> ? 8 : 4) {}

    void on_data_available(dds::DataReader* reader) override {
      typename WireOf<Bus>::Wire w;
      dds::SampleInfo info;
      while (ok(reader->take_next_sample(&w, &info))) {
        if (info.valid_data) {
          Bus b;
          from_wire(w, b);
          keys.learn(info.instance_handle, common::key_of(b));
          state.deliver(b);
        } else if (const auto change = instance_change(info.instance_state)) {
          state.instance_changed(*change, keys.key(info.instance_handle));
        }
      }
    }
    void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
      state.subscription_matched(s.current_count, s.total_count);
    }
    void on_requested_deadline_missed(dds::DataReader*,
                                      const dds::RequestedDeadlineMissedStatus& s) override {
      state.deadline_missed(keys.key(s.last_instance_handle), s.total_count);
    }
    void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& s) override {
      state.liveliness_changed(s.alive_count, s.not_alive_count);
    }
    void on_requested_incompatible_qos(dds::DataReader*,
                                       const dds::RequestedIncompatibleQosStatus& s) override {
      state.incompatible_qos(s.total_count);
    }
    void on_sample_lost(dds::DataReader*, const dds::SampleLostStatus& s) override {
      state.sample_lost(s.total_count);
    }

    common::ReaderState<Bus>& state;
    KeyBook keys;
  };

  std::shared_ptr<Core> core_;
  std::string topic_name_;
  Listener listener_;
  dds::Subscriber* subscriber_;  // owned by core_
  dds::DataReader* reader_ = nullptr;
};

}  // namespace
}  // namespace fastdds

std::unique_ptr<bus::Participant> make_fastdds_participant(const bus::BusOptions& options) {
  return std::make_unique<
      common::Participant<bus::Vendor::FastDds, fastdds::Core, fastdds::FastWriter, fastdds::FastReader>>(options);
}

}  // namespace twistmocap::backends
