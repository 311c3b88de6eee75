// Cyclone DDS 0.10 backend (C API): one domain per domain id and process (shared by our
// participants), a participant, and a topic + writer / reader per bus endpoint. QoS comes
// from bus::qos_spec() only; transports and discovery from a Cyclone XML fragment built from
// BusOptions, followed by the user's CYCLONEDDS_URI (later settings win, as in
// rmw_cyclonedds; docs/dds.md).

#include <dds/dds.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "Calibration.h"
#include "Command.h"
#include "ImuHubSample.h"
#include "ImuSample.h"
#include "Skeleton.h"
#include "Status.h"
#include "backends/common/participant.hpp"
#include "backends/cyclone/convert.hpp"
#include "backends/cyclone/convert_ros2.hpp"
#include "backends/cyclone/factory.hpp"
#include "twistmocap/bus/error.hpp"

namespace twistmocap::backends {

namespace cyclone {
namespace {

// Highest participant index probed by unicast discovery (same range as the Fast DDS backend,
// which shares the port space on one host).
constexpr int kMaxParticipantIndex = 31;

std::string error_text(dds_return_t rc) { return dds_strretcode(rc); }

/// The user's CYCLONEDDS_URI as text: inline XML kept, file URIs / paths read.
std::string user_config_text(const std::string& uri) {
  std::string text;
  std::size_t start = 0;
  while (start <= uri.size()) {
    std::size_t end = uri.find(',', start);
    if (end == std::string::npos) end = uri.size();
    std::string item = uri.substr(start, end - start);
    start = end + 1;
    while (!item.empty() && std::isspace(static_cast<unsigned char>(item.front()))) item.erase(0, 1);
    if (item.empty()) continue;
    if (item.front() == '<') {
      text += item;
      continue;
    }
    if (item.rfind("file://", 0) == 0) item = item.substr(7);
    std::ifstream f(item);
    text += std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  return text;
}

/// The one function that turns the neutral discovery option into Cyclone configuration.
/// Cyclone refuses the same interface twice, so when the user's configuration selects
/// interfaces itself, ours is left out (the user's choice wins, docs/dds.md).
std::string config_fragment(const bus::BusOptions& o, bool user_sets_interfaces) {
  std::string general, discovery;
  auto interface_xml = [&](const std::string& address) -> std::string {
    if (user_sets_interfaces) return "";
    return "<Interfaces><NetworkInterface address=\"" + address + "\"/></Interfaces>";
  };
  auto unicast_discovery = [](const std::vector<std::string>& peers) {
    std::string d = "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>" +
                    std::to_string(kMaxParticipantIndex) + "</MaxAutoParticipantIndex><Peers>";
    for (const auto& p : peers) d += "<Peer address=\"" + p + "\"/>";
    return d + "</Peers>";
  };
  switch (o.discovery) {
    case bus::Discovery::Localhost:
      general = interface_xml("127.0.0.1") + "<AllowMulticast>false</AllowMulticast>";
      discovery = unicast_discovery({"127.0.0.1"});
      break;
    case bus::Discovery::Subnet:
      general = interface_xml(o.interface_address) + "<AllowMulticast>true</AllowMulticast>";
      // Well-known unicast ports (participant index), so that participants using explicit
      // peers (either vendor) can reach this one too: a subnet host and a peers host mix.
      discovery = "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>" +
                  std::to_string(kMaxParticipantIndex) + "</MaxAutoParticipantIndex>";
      break;
    case bus::Discovery::Peers:
      if (!o.interface_address.empty()) general = interface_xml(o.interface_address);
      general += "<AllowMulticast>false</AllowMulticast>";
      discovery = unicast_discovery(o.peers);
      break;
    case bus::Discovery::Server:  // bus::validate refuses it first, naming the alternative
      throw bus::BusError("Cyclone DDS 0.10 has no discovery server: use discovery 'peers'");
  }
  std::string xml = "<CycloneDDS><Domain Id=\"any\"><General>" + general + "</General>";
  if (!discovery.empty()) xml += "<Discovery>" + discovery + "</Discovery>";
  // Fast DDS 2.9 identifies the instance of a dispose / unregister only by the key hash;
  // Cyclone sends one only when asked. Without it, dispose and ownership failover from a
  // Cyclone writer to a Fast DDS reader are lost (measured: tests/dds pubsub_test).
  xml += "<Internal><GenerateKeyhash>true</GenerateKeyhash></Internal>";
  return xml + "</Domain></CycloneDDS>";
}

/// Ours first, then the user's CYCLONEDDS_URI (a file URI list or XML), so the user's
/// settings override ours.
std::string full_config(const bus::BusOptions& o) {
  const char* user = std::getenv("CYCLONEDDS_URI");
  if (user == nullptr || *user == '\0') return config_fragment(o, false);
  const std::string text = user_config_text(user);
  const bool user_sets_interfaces = text.find("<Interfaces") != std::string::npos ||
                                    text.find("<NetworkInterfaceAddress") != std::string::npos;
  return config_fragment(o, user_sets_interfaces) + "," + user;
}

/// Cyclone allows one domain instance per id and process: participants of this process on
/// the same domain share it, and must agree on its configuration.
class DomainRegistry {
 public:
  static DomainRegistry& instance() {
    static DomainRegistry r;
    return r;
  }
  void acquire(int domain_id, const std::string& config) {
    std::lock_guard lock(mutex_);
    auto it = domains_.find(domain_id);
    if (it != domains_.end()) {
      if (it->second.config != config)
        throw bus::BusError("Cyclone: domain " + std::to_string(domain_id) +
                            " is already configured differently in this process");
      ++it->second.users;
      return;
    }
    const dds_entity_t d = dds_create_domain(static_cast<dds_domainid_t>(domain_id), config.c_str());
    if (d < 0)
      throw bus::BusError("Cyclone: cannot create domain " + std::to_string(domain_id) + ": " +
                          error_text(d) + " (check CYCLONEDDS_URI)");
    domains_.emplace(domain_id, Domain{d, config, 1});
  }
  void release(int domain_id) {
    std::lock_guard lock(mutex_);
    auto it = domains_.find(domain_id);
    if (it == domains_.end() || --it->second.users > 0) return;
    dds_delete(it->second.handle);
    domains_.erase(it);
  }

 private:
  struct Domain {
    dds_entity_t handle;
    std::string config;
    int users;
  };
  std::mutex mutex_;
  std::map<int, Domain> domains_;
};

/// Owns a dds_entity_t; dds_delete also deletes its children and waits for its listeners.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t h) : h_(h) {}
  ~Entity() { reset(); }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  void reset(dds_entity_t h = 0) {
    if (h_ > 0) dds_delete(h_);
    h_ = h;
  }
  dds_entity_t get() const { return h_; }

 private:
  dds_entity_t h_ = 0;
};

/// Owns a dds_qos_t.
struct QosHandle {
  QosHandle() : q(dds_create_qos()) {}
  ~QosHandle() { dds_delete_qos(q); }
  QosHandle(const QosHandle&) = delete;
  QosHandle& operator=(const QosHandle&) = delete;
  dds_qos_t* q;
};

struct ListenerHandle {
  explicit ListenerHandle(void* arg) : l(dds_create_listener(arg)) {}
  ~ListenerHandle() { dds_delete_listener(l); }
  ListenerHandle(const ListenerHandle&) = delete;
  ListenerHandle& operator=(const ListenerHandle&) = delete;
  dds_listener_t* l;
};

void apply_common(const bus::QosSpec& s, dds_qos_t* q) {
  dds_qset_reliability(q, s.reliability == bus::Reliability::Reliable ? DDS_RELIABILITY_RELIABLE
                                                                      : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_durability(q, s.durability == bus::Durability::TransientLocal ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                         : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, s.history_depth);
  if (s.deadline) dds_qset_deadline(q, s.deadline->count());
  if (s.liveliness_lease) dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, s.liveliness_lease->count());
  dds_qset_ownership(q, s.ownership == bus::Ownership::Exclusive ? DDS_OWNERSHIP_EXCLUSIVE
                                                                 : DDS_OWNERSHIP_SHARED);
}

/// The generated type and its topic descriptor for each bus value.
template <class Bus>
struct WireOf;
#define TWISTMOCAP_CYCLONE_WIRE(T)                                                      \
  template <>                                                                           \
  struct WireOf<bus::T> {                                                               \
    using Wire = twistmocap_msg_##T;                                                    \
    static constexpr const dds_topic_descriptor_t* descriptor = &twistmocap_msg_##T##_desc; \
  };
TWISTMOCAP_CYCLONE_WIRE(ImuSample)
TWISTMOCAP_CYCLONE_WIRE(ImuHubSample)
TWISTMOCAP_CYCLONE_WIRE(Skeleton)
TWISTMOCAP_CYCLONE_WIRE(Calibration)
TWISTMOCAP_CYCLONE_WIRE(Command)
TWISTMOCAP_CYCLONE_WIRE(Status)
#undef TWISTMOCAP_CYCLONE_WIRE
#define TWISTMOCAP_CYCLONE_ROS2_WIRE(T, CType)                                 \
  template <>                                                                  \
  struct WireOf<bus::ros2::T> {                                                \
    using Wire = CType;                                                        \
    static constexpr const dds_topic_descriptor_t* descriptor = &CType##_desc; \
  };
TWISTMOCAP_CYCLONE_ROS2_WIRE(TFMessage, tf2_msgs_msg_dds__TFMessage_)
TWISTMOCAP_CYCLONE_ROS2_WIRE(JointState, sensor_msgs_msg_dds__JointState_)
TWISTMOCAP_CYCLONE_ROS2_WIRE(String, std_msgs_msg_dds__String_)
TWISTMOCAP_CYCLONE_ROS2_WIRE(Imu, sensor_msgs_msg_dds__Imu_)
#undef TWISTMOCAP_CYCLONE_ROS2_WIRE

/// Invalid samples and instance lookups fill only the key fields of a Wire (nothing at all on
/// a keyless ROS topic: its strings may be null there).
template <class Bus, class Wire>
bus::InstanceKey key_of_wire(const Wire& w) {
  if constexpr (!common::kHasKey<Bus>) {
    return {};
  } else if constexpr (std::is_same_v<Bus, bus::ImuHubSample>) {
    return {w.subject_id, w.hub_id};  // the keys only: the rest of the sample is not filled in
  } else {
    Bus b;
    from_wire(w, b);
    return common::key_of(b);
  }
}

/// A ROS value's C struct points into scratch arrays (convert_ros2.hpp); ours need none.
template <class Bus, class Wire>
void fill_wire(const Bus& b, Wire& w, WriteScratch& scratch) {
  if constexpr (requires { to_wire(b, w, scratch); })
    to_wire(b, w, scratch);
  else
    to_wire(b, w);
}

/// What a ROS-facing endpoint announces, as rmw_cyclonedds does: the type hash in USER_DATA.
template <class Setup>
void apply_ros2(const Setup& setup, dds_qos_t* q) {
  if (setup.ros2) dds_qset_userdata(q, setup.user_data.data(), setup.user_data.size());
}

/// DDS-Security (docs/security.md): Cyclone's builtin plugins (libdds_security_{auth,ac,crypto},
/// loaded by plain name) configured by participant QoS properties, files as file: URIs.
void apply_security(const bus::BusOptions& o, dds_qos_t* q) {
  if (!o.security_dir) return;
  const bus::SecurityFiles f = bus::security_files(*o.security_dir);
  auto set = [&](const std::string& name, const std::string& value) { dds_qset_prop(q, name.c_str(), value.c_str()); };
  for (const char* plugin : {"auth", "access", "crypto"}) {
    const std::string kind = plugin, base = "dds.sec." + kind + ".library.";
    const std::string lib = kind == "access" ? "ac" : kind;
    const std::string fn = kind == "auth" ? "authentication" : kind == "access" ? "access_control" : "crypto";
    set(base + "path", "dds_security_" + lib);
    set(base + "init", "init_" + fn);
    set(base + "finalize", "finalize_" + fn);
  }
  set("dds.sec.auth.identity_ca", "file:" + f.identity_ca);
  set("dds.sec.auth.identity_certificate", "file:" + f.certificate);
  set("dds.sec.auth.private_key", "file:" + f.private_key);
  if (!f.crl.empty()) set("org.eclipse.cyclonedds.sec.auth.crl", "file:" + f.crl);
  set("dds.sec.access.permissions_ca", "file:" + f.permissions_ca);
  set("dds.sec.access.governance", "file:" + f.governance);
  set("dds.sec.access.permissions", "file:" + f.permissions);
}

class Core {
 public:
  explicit Core(const bus::BusOptions& o) : domain_id_(o.domain_id) {
    DomainRegistry::instance().acquire(o.domain_id, full_config(o));
    QosHandle qos;
    dds_qset_entity_name(qos.q, o.name.c_str());
    apply_security(o, qos.q);
    const dds_entity_t p = dds_create_participant(static_cast<dds_domainid_t>(o.domain_id), qos.q, nullptr);
    if (p < 0) {
      DomainRegistry::instance().release(o.domain_id);
      throw bus::BusError("Cyclone: cannot create a participant on domain " +
                          std::to_string(o.domain_id) + ": " + error_text(p) +
                          (o.security_dir ? " (security enclave " + *o.security_dir +
                                                ": expired or foreign certificate, or permissions not valid now or "
                                                "not for this domain?)"
                                          : std::string()));
    }
    participant_ = std::make_unique<Entity>(p);
  }
  ~Core() {
    participant_.reset();
    DomainRegistry::instance().release(domain_id_);
  }
  Core(const Core&) = delete;
  Core& operator=(const Core&) = delete;

  dds_entity_t participant() const { return participant_->get(); }

  /// The parent of a writer in `partition`: the participant for the default partition (its
  /// implicit publisher, as before), else a publisher of that partition made on first use and
  /// shared by its writers. Deleted with the participant (its child).
  dds_entity_t publisher(const std::string& partition) { return parent(partition, publishers_, true); }
  /// The same for readers: the participant, or a subscriber of that partition.
  dds_entity_t subscriber(const std::string& partition) { return parent(partition, subscribers_, false); }

 private:
  dds_entity_t parent(const std::string& partition, std::map<std::string, dds_entity_t>& made, bool publisher) {
    if (partition.empty()) return participant();
    std::lock_guard lock(mutex_);
    auto it = made.find(partition);
    if (it != made.end()) return it->second;
    QosHandle qos;
    dds_qset_partition1(qos.q, partition.c_str());
    const dds_entity_t e = publisher ? dds_create_publisher(participant(), qos.q, nullptr)
                                     : dds_create_subscriber(participant(), qos.q, nullptr);
    if (e < 0)
      throw bus::BusError(std::string("Cyclone: cannot create a ") + (publisher ? "publisher" : "subscriber") +
                          " for partition " + partition + ": " + error_text(e));
    return made.emplace(partition, e).first->second;
  }

  int domain_id_;
  std::unique_ptr<Entity> participant_;
  std::mutex mutex_;
  std::map<std::string, dds_entity_t> publishers_, subscribers_;
};

/// `entity` if it was created; otherwise a BusError naming `what` failed.
dds_entity_t created(dds_entity_t entity, const std::string& what) {
  if (entity < 0) throw bus::BusError("Cyclone: cannot create " + what + ": " + error_text(entity));
  return entity;
}

dds_entity_t make_topic(const Core& core, const dds_topic_descriptor_t* desc, const std::string& name) {
  return created(dds_create_topic(core.participant(), desc, name.c_str(), nullptr, nullptr), "topic " + name);
}

/// The topic and writer entities of one bus writer (common::Writer holds the neutral part).
template <class Bus>
class CycloneWriter {
 public:
  using Wire = typename WireOf<Bus>::Wire;

  CycloneWriter(std::shared_ptr<Core> core, const common::WriterSetup& setup, common::MatchState& match)
      : core_(std::move(core)), match_(match) {
    topic_.reset(make_topic(*core_, WireOf<Bus>::descriptor, setup.topic_name));
    QosHandle qos;
    apply_common(setup.qos, qos.q);
    dds_qset_ownership_strength(qos.q, setup.ownership_strength);
    apply_ros2(setup, qos.q);
    if (setup.qos.durability == bus::Durability::TransientLocal)
      // DDS-NOTES: without this Cyclone replays only one sample per instance to late joiners.
      dds_qset_durability_service(qos.q, 0, DDS_HISTORY_KEEP_LAST, setup.qos.history_depth,
                                  DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
    ListenerHandle listener(this);
    dds_lset_publication_matched(listener.l, &CycloneWriter::on_publication_matched);
    writer_.reset(created(dds_create_writer(core_->publisher(setup.partition), topic_.get(), qos.q, listener.l),
                          "a writer on " + setup.topic_name));
  }

  bool write(const Bus& sample) { return succeeded(dds_write, sample); }
  bool dispose(const Bus& keyed) { return succeeded(dds_dispose, keyed); }
  bool unregister(const Bus& keyed) { return succeeded(dds_unregister_instance, keyed); }
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout) {
    return dds_wait_for_acks(writer_.get(), DDS_MSECS(timeout.count())) == DDS_RETCODE_OK;
  }

 private:
  template <class Operation>
  bool succeeded(Operation operation, const Bus& b) {
    Wire w{};
    WriteScratch scratch;
    fill_wire(b, w, scratch);
    return operation(writer_.get(), &w) == DDS_RETCODE_OK;
  }
  static void on_publication_matched(dds_entity_t, const dds_publication_matched_status_t s, void* arg) {
    static_cast<CycloneWriter*>(arg)->match_.set(s.current_count);
  }

  std::shared_ptr<Core> core_;
  common::MatchState& match_;
  Entity topic_;
  Entity writer_;  // deleted first; dds_delete waits for a running listener, so `this` stays valid
};

std::optional<bus::ReaderEventKind> instance_change(dds_instance_state_t state) {
  if (state == DDS_IST_NOT_ALIVE_DISPOSED) return bus::ReaderEventKind::InstanceDisposed;
  if (state == DDS_IST_NOT_ALIVE_NO_WRITERS) return bus::ReaderEventKind::InstanceNoWriters;
  return std::nullopt;
}

/// The topic and reader entities of one bus reader; its listener feeds common::ReaderState.
template <class Bus>
class CycloneReader {
 public:
  using Wire = typename WireOf<Bus>::Wire;

  CycloneReader(std::shared_ptr<Core> core, const common::ReaderSetup& setup, common::ReaderState<Bus>& state)
      : core_(std::move(core)), state_(state) {
    topic_.reset(make_topic(*core_, WireOf<Bus>::descriptor, setup.topic_name));
    QosHandle qos;
    apply_common(setup.qos, qos.q);
    apply_ros2(setup, qos.q);
    ListenerHandle listener(this);
    dds_lset_data_available(listener.l, &CycloneReader::on_data_available);
    dds_lset_subscription_matched(listener.l, &CycloneReader::on_subscription_matched);
    dds_lset_requested_deadline_missed(listener.l, &CycloneReader::on_deadline_missed);
    dds_lset_liveliness_changed(listener.l, &CycloneReader::on_liveliness_changed);
    dds_lset_requested_incompatible_qos(listener.l, &CycloneReader::on_incompatible_qos);
    dds_lset_sample_lost(listener.l, &CycloneReader::on_sample_lost);
    reader_.reset(created(dds_create_reader(core_->subscriber(setup.partition), topic_.get(), qos.q, listener.l),
                          "a reader on " + setup.topic_name));
  }

 private:
  static constexpr std::size_t kBatch = 16;

  // Listener callbacks run on Cyclone's threads: convert and hand over, nothing else.
  static common::ReaderState<Bus>& state(void* arg) { return static_cast<CycloneReader*>(arg)->state_; }
  static void on_data_available(dds_entity_t reader, void* arg) {
    static_cast<CycloneReader*>(arg)->drain(reader);
  }
  // Loaned samples (null buffers): Cyclone owns whatever strings and sequences they hold,
  // and gets them back with dds_return_loan — nothing to free here, nothing leaks.
  void drain(dds_entity_t reader) {
    std::lock_guard lock(drain_mutex_);  // one drain at a time keeps the delivery order
    void* ptrs[kBatch];
    dds_sample_info_t infos[kBatch];
    for (;;) {
      std::fill(std::begin(ptrs), std::end(ptrs), nullptr);
      const dds_return_t n = dds_take(reader, ptrs, infos, kBatch, kBatch);
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        const Wire& w = *static_cast<const Wire*>(ptrs[i]);
        if (infos[i].valid_data) {
          Bus b;
          from_wire(w, b);
          state_.deliver(b);
        } else if (const auto change = instance_change(infos[i].instance_state)) {
          state_.instance_changed(*change, key_of_wire<Bus>(w));
        }
      }
      dds_return_loan(reader, ptrs, n);
      if (static_cast<std::size_t>(n) < kBatch) break;
    }
  }
  static void on_subscription_matched(dds_entity_t, const dds_subscription_matched_status_t s, void* arg) {
    state(arg).subscription_matched(s.current_count, s.total_count);
  }
  static void on_deadline_missed(dds_entity_t reader, const dds_requested_deadline_missed_status_t s, void* arg) {
    bus::InstanceKey key;
    if constexpr (common::kHasKey<Bus>) {  // keyless (ROS) types: one instance, key {0, 0}
      Wire w{};
      if (dds_instance_get_key(reader, s.last_instance_handle, &w) == DDS_RETCODE_OK) key = key_of_wire<Bus>(w);
    }
    state(arg).deadline_missed(key, s.total_count);
  }
  static void on_liveliness_changed(dds_entity_t, const dds_liveliness_changed_status_t s, void* arg) {
    state(arg).liveliness_changed(s.alive_count, s.not_alive_count);
  }
  static void on_incompatible_qos(dds_entity_t, const dds_requested_incompatible_qos_status_t s, void* arg) {
    state(arg).incompatible_qos(s.total_count);
  }
  static void on_sample_lost(dds_entity_t, const dds_sample_lost_status_t s, void* arg) {
    state(arg).sample_lost(s.total_count);
  }

  std::shared_ptr<Core> core_;
  common::ReaderState<Bus>& state_;
  std::mutex drain_mutex_;
  Entity topic_;
  Entity reader_;  // deleted first, as the writer's
};

}  // namespace
}  // namespace cyclone

std::unique_ptr<bus::Participant> make_cyclone_participant(const bus::BusOptions& options) {
  return std::make_unique<
      common::Participant<bus::Vendor::Cyclone, cyclone::Core, cyclone::CycloneWriter, cyclone::CycloneReader>>(
      options);
}

}  // namespace twistmocap::backends
