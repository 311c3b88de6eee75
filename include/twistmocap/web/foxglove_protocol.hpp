#pragma once
// The Foxglove WebSocket protocol v1 (subprotocol "foxglove.websocket.v1",
// github.com/foxglove/ws-protocol docs/spec.md) as pure functions: the server's JSON and binary
// messages out, the client's in. Only what the dashboard serves: channels, subscriptions,
// client publishing, status. No sockets here (foxglove_server.hpp).
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace twistmocap::web::foxglove {

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";

using ChannelId = std::uint32_t;
using SubscriptionId = std::uint32_t;
using ClientChannelId = std::uint32_t;

/// A server channel (spec "Advertise"): `schema` is ros2msg text for cdr, JSON Schema for json.
struct Channel {
  ChannelId id = 0;
  std::string topic;
  std::string encoding;         ///< "cdr" | "json"
  std::string schema_name;
  std::string schema;
  std::string schema_encoding;  ///< "ros2msg" | "jsonschema" | "" (deduced from encoding)
};

/// A channel a client advertised for publishing ("Client Advertise").
struct ClientChannel {
  ClientChannelId id = 0;
  std::string topic;
  std::string encoding;
  std::string schema_name;
};

enum class StatusLevel : std::uint8_t { Info = 0, Warning = 1, Error = 2 };

// ---- server → client ------------------------------------------------------------------
std::string server_info(std::string_view name, const std::vector<std::string>& capabilities,
                        const std::vector<std::string>& supported_encodings,
                        const std::map<std::string, std::string>& metadata, std::string_view session_id);
std::string advertise(const std::vector<Channel>& channels);
std::string unadvertise(const std::vector<ChannelId>& ids);
std::string status(StatusLevel level, std::string_view message);
/// Binary "Message Data": opcode 0x01, subscription id (u32 LE), receive time [ns] (u64 LE), payload.
std::string message_data(SubscriptionId subscription, std::uint64_t receive_ns, std::string_view payload);

// ---- client → server ------------------------------------------------------------------
struct Subscribe {
  std::vector<std::pair<SubscriptionId, ChannelId>> subscriptions;
};
struct Unsubscribe {
  std::vector<SubscriptionId> ids;
};
struct Advertise {
  std::vector<ClientChannel> channels;
};
struct Unadvertise {
  std::vector<ClientChannelId> ids;
};
/// An op this server does not implement (parameters, services, …): answered with a status.
struct UnsupportedOp {
  std::string op;
};
using ClientOp = std::variant<Subscribe, Unsubscribe, Advertise, Unadvertise, UnsupportedOp>;

/// Binary "Client Message Data": opcode 0x01, channel id (u32 LE), payload.
struct ClientMessageData {
  ClientChannelId channel = 0;
  std::string payload;
};

/// Malformed client input (not JSON, missing or mistyped fields, short binary): the message.
class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

ClientOp parse_client_text(std::string_view text);                  ///< throws ProtocolError
ClientMessageData parse_client_binary(std::string_view bytes);      ///< throws ProtocolError

}  // namespace twistmocap::web::foxglove
