// The session layout (session.hpp): channel names, rosbag2's QoS YAML, the metadata record,
// writing through McapWriter + bus::cdr and reading back.

#include "twistmocap/nodes/session.hpp"

#include <algorithm>
#include <charconv>
#include <set>
#include <sstream>
#include <tuple>

#include "twistmocap/bus/cdr.hpp"
#include "twistmocap/io/csv.hpp"
#include "twistmocap/io/error.hpp"
#include "twistmocap/io/mcap_reader.hpp"

#ifndef TWISTMOCAP_VERSION
#define TWISTMOCAP_VERSION "unknown"
#endif

namespace twistmocap::nodes {

std::string_view twistmocap_version() { return TWISTMOCAP_VERSION; }

std::string sensor_map_yaml(const SensorMap& map) {
  std::string y = "# sensor map (docs/body-model.md)\nversion: 1\nsensors:\n";
  for (std::size_t s = 0; s < kSegmentCount; ++s)
    if (auto id = map.sensor_on(static_cast<SegmentId>(s)))
      y += "  " + std::to_string(*id) + ": " + std::string(kSegmentNames[s]) + "\n";
  return y;
}

std::string body_model_yaml(double height_m, const std::string& subject) {
  std::string h;
  io::append_number(h, height_m);
  std::string y = "# body model scaled from the height (docs/body-model.md)\nversion: 1\n";
  if (!subject.empty()) y += "subject: \"" + subject + "\"\n";
  return y + "height_m: " + h + "\n";
}

std::string session_topic(std::string_view dds_topic) {
  if (dds_topic.starts_with("rt/")) dds_topic.remove_prefix(2);  // keep the '/'
  else if (!dds_topic.starts_with('/')) return "/" + std::string(dds_topic);
  return std::string(dds_topic);
}

namespace {

void append_duration(std::string& y, const char* key, const std::optional<std::chrono::nanoseconds>& d) {
  // rmw's RMW_DURATION_INFINITE.
  std::int64_t sec = 9223372036, nsec = 854775807;
  if (d) {
    sec = d->count() / 1'000'000'000;
    nsec = d->count() % 1'000'000'000;
  }
  y += "  ";
  y += key;
  y += ":\n    sec: " + std::to_string(sec) + "\n    nsec: " + std::to_string(nsec) + "\n";
}

std::string join_ids(const std::vector<std::uint32_t>& ids) {
  std::string s;
  for (auto id : ids) {
    if (!s.empty()) s += ',';
    s += std::to_string(id);
  }
  return s;
}

template <class N>
N parse_number(const std::string& text, const std::string& source, const std::string& key) {
  N v{};
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || p != text.data() + text.size())
    throw io::InputError(source, "session metadata '" + key + "': not a number: '" + text + "'");
  return v;
}

}  // namespace

std::string offered_qos_profiles_yaml(const bus::QosSpec& q) {
  std::string y = "- history: 1\n  depth: " + std::to_string(q.history_depth) + "\n";
  y += "  reliability: " + std::string(q.reliability == bus::Reliability::Reliable ? "1" : "2") + "\n";
  y += "  durability: " + std::string(q.durability == bus::Durability::TransientLocal ? "1" : "2") + "\n";
  append_duration(y, "deadline", q.deadline);
  append_duration(y, "lifespan", std::nullopt);
  y += "  liveliness: 1\n";
  append_duration(y, "liveliness_lease_duration", q.liveliness_lease);
  y += "  avoid_ros_namespace_conventions: false\n";
  return y;
}

// ---------------------------------------------------------------------------------------------
// Metadata record.

std::map<std::string, std::string> SessionMetadata::to_record() const {
  std::map<std::string, std::string> m;
  m["format_version"] = std::to_string(format_version);
  m["subject_ids"] = join_ids(subject_ids);
  if (height_m) {
    std::string h;
    io::append_number(h, *height_m);
    m["height_m"] = h;
  }
  m["body_model_yaml"] = body_model_yaml;
  m["sensor_map_yaml"] = sensor_map_yaml;
  m["notes"] = notes;
  std::string t;
  for (const auto& label : trials) t += label + "\n";
  m["trials"] = t;
  m["vendor"] = vendor;
  m["domain"] = std::to_string(domain);
  m["start_time_ns"] = std::to_string(start_time_ns);
  m["twistmocap_version"] = twistmocap_version.empty() ? std::string(nodes::twistmocap_version()) : twistmocap_version;
  m["ros2"] = ros2 ? "true" : "false";
  return m;
}

SessionMetadata SessionMetadata::from_record(const std::map<std::string, std::string>& v, const std::string& source) {
  SessionMetadata m;
  auto get = [&](const char* key) -> const std::string* {
    const auto it = v.find(key);
    return it == v.end() ? nullptr : &it->second;
  };
  if (auto* s = get("format_version")) m.format_version = parse_number<int>(*s, source, "format_version");
  if (auto* s = get("subject_ids")) {
    std::stringstream in(*s);
    for (std::string item; std::getline(in, item, ',');)
      if (!item.empty()) m.subject_ids.push_back(parse_number<std::uint32_t>(item, source, "subject_ids"));
  }
  if (auto* s = get("height_m"); s && !s->empty()) m.height_m = parse_number<double>(*s, source, "height_m");
  if (auto* s = get("body_model_yaml")) m.body_model_yaml = *s;
  if (auto* s = get("sensor_map_yaml")) m.sensor_map_yaml = *s;
  if (auto* s = get("notes")) m.notes = *s;
  if (auto* s = get("trials")) {
    std::stringstream in(*s);
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) m.trials.push_back(line);
  }
  if (auto* s = get("vendor")) m.vendor = *s;
  if (auto* s = get("domain"); s && !s->empty()) m.domain = parse_number<int>(*s, source, "domain");
  if (auto* s = get("start_time_ns"); s && !s->empty())
    m.start_time_ns = parse_number<std::int64_t>(*s, source, "start_time_ns");
  if (auto* s = get("twistmocap_version")) m.twistmocap_version = *s;
  if (auto* s = get("ros2")) m.ros2 = *s == "true";
  return m;
}

// ---------------------------------------------------------------------------------------------
// Writing.

struct SessionWriter::Impl {
  io::McapWriter mcap;
  std::map<std::string, std::uint16_t> schemas;                       ///< schema name → id
  std::map<std::pair<std::string, std::string>, std::uint16_t> channels;  ///< (schema, DDS topic) → id
  std::map<std::uint16_t, std::uint32_t> sequence;                    ///< per channel
  std::vector<std::byte> buffer;

  Impl(const std::string& path, const io::McapWriterOptions& o) : mcap(path, o) {}

  template <class T>
  std::uint16_t channel(std::string_view dds_topic, const bus::QosSpec& qos) {
    const std::string schema(bus::cdr::schema_name<T>());
    const auto key = std::make_pair(schema, std::string(dds_topic));
    if (const auto it = channels.find(key); it != channels.end()) return it->second;
    auto s = schemas.find(schema);
    if (s == schemas.end())
      s = schemas.emplace(schema, mcap.add_schema({schema, "ros2msg", bus::cdr::schema_text<T>()})).first;
    io::McapChannel c;
    c.schema_id = s->second;
    c.topic = session_topic(dds_topic);
    c.message_encoding = "cdr";
    c.metadata["offered_qos_profiles"] = offered_qos_profiles_yaml(qos);
    c.metadata["twistmocap/dds_topic"] = std::string(dds_topic);
    const std::uint16_t id = mcap.add_channel(c);
    channels.emplace(key, id);
    return id;
  }
};

SessionWriter::SessionWriter(const std::string& path, const io::McapWriterOptions& options, SessionMetadata metadata)
    : impl_(std::make_unique<Impl>(path, options)) {
  if (metadata.twistmocap_version.empty()) metadata.twistmocap_version = std::string(twistmocap_version());
  impl_->mcap.write_metadata(std::string(kSessionMetadataName), metadata.to_record());
  const auto attach = [&](const char* name, const std::string& text) {
    if (text.empty()) return;
    impl_->mcap.write_attachment(name, "application/yaml", static_cast<std::uint64_t>(metadata.start_time_ns),
                                 std::as_bytes(std::span(text.data(), text.size())));
  };
  attach("body.yaml", metadata.body_model_yaml);
  attach("sensors.yaml", metadata.sensor_map_yaml);
}

SessionWriter::~SessionWriter() = default;

template <class T>
void SessionWriter::write(const T& message, std::string_view dds_topic, const bus::QosSpec& qos,
                          std::uint64_t log_time_ns, std::uint64_t publish_time_ns) {
  Impl& I = *impl_;
  const std::uint16_t id = I.channel<T>(dds_topic, qos);
  I.buffer.clear();
  bus::cdr::encode_into(message, I.buffer);
  I.mcap.write_message(id, I.sequence[id]++, log_time_ns, publish_time_ns, I.buffer);
}

template void SessionWriter::write(const bus::ImuSample&, std::string_view, const bus::QosSpec&, std::uint64_t,
                                   std::uint64_t);
template void SessionWriter::write(const bus::ImuHubSample&, std::string_view, const bus::QosSpec&, std::uint64_t,
                                   std::uint64_t);
template void SessionWriter::write(const bus::Skeleton&, std::string_view, const bus::QosSpec&, std::uint64_t,
                                   std::uint64_t);
template void SessionWriter::write(const bus::Calibration&, std::string_view, const bus::QosSpec&, std::uint64_t,
                                   std::uint64_t);
template void SessionWriter::write(const bus::Command&, std::string_view, const bus::QosSpec&, std::uint64_t,
                                   std::uint64_t);
template void SessionWriter::write(const bus::Status&, std::string_view, const bus::QosSpec&, std::uint64_t,
                                   std::uint64_t);
template void SessionWriter::write(const bus::ros2::TFMessage&, std::string_view, const bus::QosSpec&, std::uint64_t,
                                   std::uint64_t);
template void SessionWriter::write(const bus::ros2::JointState&, std::string_view, const bus::QosSpec&, std::uint64_t,
                                   std::uint64_t);
template void SessionWriter::write(const bus::ros2::String&, std::string_view, const bus::QosSpec&, std::uint64_t,
                                   std::uint64_t);

io::McapWriter& SessionWriter::file() { return impl_->mcap; }

// ---------------------------------------------------------------------------------------------
// Reading.

namespace {

template <class T>
void decode_into(std::vector<Recorded<T>>& out, const io::McapMessage& m, const std::string& path,
                 const std::string& topic) {
  try {
    out.push_back({bus::cdr::decode<T>(m.data), m.log_time_ns, m.publish_time_ns, m.sequence});
  } catch (const std::exception& e) {
    throw io::InputError(path, "message " + std::to_string(m.sequence) + " on " + topic + " does not decode: " + e.what());
  }
}

}  // namespace

SessionContents read_session(const std::string& path) {
  const io::McapReader reader(path);
  SessionContents s;
  s.truncated = reader.truncated();
  s.truncation_reason = reader.truncation_reason();
  for (const auto& md : reader.metadata())
    if (md.name == kSessionMetadataName) s.metadata = SessionMetadata::from_record(md.values, path);
  enum class Kind { Imu, ImuHub, Skeleton, Calibration, Status, Command, Other };
  std::map<std::uint16_t, std::pair<Kind, std::string>> kinds;
  for (const auto& [id, c] : reader.channels()) {
    Kind k = Kind::Other;
    if (const auto sc = reader.schemas().find(c.schema_id); sc != reader.schemas().end()) {
      const std::string& n = sc->second.name;
      if (n == bus::cdr::schema_name<bus::ImuSample>()) k = Kind::Imu;
      else if (n == bus::cdr::schema_name<bus::ImuHubSample>()) k = Kind::ImuHub;
      else if (n == bus::cdr::schema_name<bus::Skeleton>()) k = Kind::Skeleton;
      else if (n == bus::cdr::schema_name<bus::Calibration>()) k = Kind::Calibration;
      else if (n == bus::cdr::schema_name<bus::Status>()) k = Kind::Status;
      else if (n == bus::cdr::schema_name<bus::Command>()) k = Kind::Command;
    }
    kinds[id] = {c.message_encoding == "cdr" ? k : Kind::Other, c.topic};
  }
  reader.for_each_message([&](const io::McapMessage& m) {
    const auto it = kinds.find(m.channel_id);
    if (it == kinds.end()) return;
    const auto& [kind, topic] = it->second;
    ++s.messages_per_topic[topic];
    switch (kind) {
      case Kind::Imu: decode_into(s.imu, m, path, topic); break;
      case Kind::ImuHub: {
        // A hub's elements are per-sensor samples (docs/dds.md): replay and process see them so.
        std::vector<Recorded<bus::ImuHubSample>> hub;
        decode_into(hub, m, path, topic);
        for (const auto& e : hub.front().message.samples)
          s.imu.push_back({e, m.log_time_ns, m.publish_time_ns, m.sequence});
        break;
      }
      case Kind::Skeleton: decode_into(s.skeletons, m, path, topic); break;
      case Kind::Calibration: decode_into(s.calibrations, m, path, topic); break;
      case Kind::Status: decode_into(s.status, m, path, topic); break;
      case Kind::Command: decode_into(s.commands, m, path, topic); break;
      case Kind::Other: break;
    }
  });
  return s;
}

std::map<std::uint32_t, std::vector<bus::ImuSample>> imu_by_sensor(const SessionContents& session,
                                                                   std::uint32_t subject_id) {
  std::map<std::uint32_t, std::vector<bus::ImuSample>> out;
  for (const auto& r : session.imu)
    if (r.message.subject_id == subject_id) out[r.message.sensor_id].push_back(r.message);
  for (auto& [id, v] : out) {
    std::stable_sort(v.begin(), v.end(),
                     [](const bus::ImuSample& a, const bus::ImuSample& b) { return a.sequence_number < b.sequence_number; });
    v.erase(std::unique(v.begin(), v.end(),
                        [](const bus::ImuSample& a, const bus::ImuSample& b) {
                          return a.sequence_number == b.sequence_number;
                        }),
            v.end());
  }
  return out;
}

std::vector<std::uint32_t> session_subjects(const SessionContents& session) {
  std::set<std::uint32_t> ids;
  for (const auto& r : session.imu) ids.insert(r.message.subject_id);
  for (const auto& r : session.skeletons) ids.insert(r.message.subject_id);
  for (const auto& r : session.calibrations) ids.insert(r.message.subject_id);
  return {ids.begin(), ids.end()};
}

}  // namespace twistmocap::nodes
