#include "twistmocap/web/foxglove_protocol.hpp"

#include <limits>

#include <nlohmann/json.hpp>

namespace twistmocap::web::foxglove {
namespace {

using nlohmann::json;

void put_le(std::string& out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

std::uint32_t get_u32(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number_unsigned() || it->get<std::uint64_t>() > std::numeric_limits<std::uint32_t>::max())
    throw ProtocolError(std::string("field '") + key + "' must be an unsigned 32-bit number");
  return static_cast<std::uint32_t>(it->get<std::uint64_t>());
}

std::string get_string(const json& j, const char* key, bool required = true) {
  const auto it = j.find(key);
  if (it == j.end()) {
    if (required) throw ProtocolError(std::string("field '") + key + "' missing");
    return {};
  }
  if (!it->is_string()) throw ProtocolError(std::string("field '") + key + "' must be a string");
  return it->get<std::string>();
}

const json& get_array(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_array()) throw ProtocolError(std::string("field '") + key + "' must be an array");
  return *it;
}

std::vector<std::uint32_t> id_array(const json& j, const char* key) {
  std::vector<std::uint32_t> ids;
  for (const json& v : get_array(j, key)) {
    if (!v.is_number_unsigned() || v.get<std::uint64_t>() > std::numeric_limits<std::uint32_t>::max())
      throw ProtocolError(std::string("'") + key + "' must hold unsigned 32-bit numbers");
    ids.push_back(static_cast<std::uint32_t>(v.get<std::uint64_t>()));
  }
  return ids;
}

}  // namespace

std::string server_info(std::string_view name, const std::vector<std::string>& capabilities,
                        const std::vector<std::string>& supported_encodings,
                        const std::map<std::string, std::string>& metadata, std::string_view session_id) {
  json j{{"op", "serverInfo"}, {"name", name}, {"capabilities", capabilities}};
  if (!supported_encodings.empty()) j["supportedEncodings"] = supported_encodings;
  j["metadata"] = metadata;
  if (!session_id.empty()) j["sessionId"] = session_id;
  return j.dump();
}

std::string advertise(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const Channel& c : channels) {
    json e{{"id", c.id}, {"topic", c.topic}, {"encoding", c.encoding}, {"schemaName", c.schema_name},
           {"schema", c.schema}};
    if (!c.schema_encoding.empty()) e["schemaEncoding"] = c.schema_encoding;
    list.push_back(std::move(e));
  }
  return json{{"op", "advertise"}, {"channels", std::move(list)}}.dump();
}

std::string unadvertise(const std::vector<ChannelId>& ids) {
  return json{{"op", "unadvertise"}, {"channelIds", ids}}.dump();
}

std::string status(StatusLevel level, std::string_view message) {
  // Invalid UTF-8 in a message (a file name, say) must not make dump() throw.
  return json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}}.dump(
      -1, ' ', false, json::error_handler_t::replace);
}

std::string message_data(SubscriptionId subscription, std::uint64_t receive_ns, std::string_view payload) {
  std::string out;
  out.reserve(13 + payload.size());
  out.push_back(0x01);
  put_le(out, subscription, 4);
  put_le(out, receive_ns, 8);
  out.append(payload);
  return out;
}

ClientOp parse_client_text(std::string_view text) {
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw ProtocolError("not JSON");
  if (!j.is_object()) throw ProtocolError("not a JSON object");
  const std::string op = get_string(j, "op");
  if (op == "subscribe") {
    Subscribe s;
    for (const json& e : get_array(j, "subscriptions")) {
      if (!e.is_object()) throw ProtocolError("'subscriptions' must hold objects");
      s.subscriptions.emplace_back(get_u32(e, "id"), get_u32(e, "channelId"));
    }
    return s;
  }
  if (op == "unsubscribe") return Unsubscribe{id_array(j, "subscriptionIds")};
  if (op == "advertise") {
    Advertise a;
    for (const json& e : get_array(j, "channels")) {
      if (!e.is_object()) throw ProtocolError("'channels' must hold objects");
      a.channels.push_back({get_u32(e, "id"), get_string(e, "topic"), get_string(e, "encoding"),
                            get_string(e, "schemaName", false)});
    }
    return a;
  }
  if (op == "unadvertise") return Unadvertise{id_array(j, "channelIds")};
  return UnsupportedOp{op};
}

ClientMessageData parse_client_binary(std::string_view bytes) {
  if (bytes.size() < 5) throw ProtocolError("binary message shorter than its 5-byte header");
  const auto b = [&](std::size_t i) { return static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])); };
  if (b(0) != 0x01) throw ProtocolError("unsupported binary opcode " + std::to_string(b(0)));
  ClientMessageData m;
  m.channel = b(1) | (b(2) << 8) | (b(3) << 16) | (b(4) << 24);
  m.payload.assign(bytes.substr(5));
  return m;
}

}  // namespace twistmocap::web::foxglove
