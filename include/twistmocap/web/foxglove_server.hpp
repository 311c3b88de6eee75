#pragma once
// A Foxglove WebSocket (v1) server: advertises channels, streams each published message to the
// connections subscribed to its channel, and hands client-published messages to the owner —
// only from connections that presented the operator token. Foxglove and Lichtblick connect to
// it as to foxglove_bridge; the dashboard page is one more client (docs/dashboard.md).
//
// Authorisation: the WebSocket URL's query `token=…` (the page takes it from the link's
// `#token=…` fragment, which browsers never send in HTTP requests). A connection without the
// right token is read-only: its client advertisements are answered with an error status
// ("read-only: …") and its messages are dropped and counted.
//
// Latched channels keep the last message per key (a subject) and send them to a new
// subscriber at once, as transient-local DDS readers get the calibration in force.
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "twistmocap/web/foxglove_protocol.hpp"
#include "twistmocap/web/ws_server.hpp"

namespace twistmocap::web {

struct FoxgloveServerOptions {
  WsServerOptions ws;                          ///< subprotocol forced to foxglove.websocket.v1
  std::string name = "twistmocap";             ///< serverInfo name
  std::string operator_token;                  ///< empty: nobody may publish
  std::map<std::string, std::string> metadata; ///< serverInfo metadata (plus "operator" per connection)
  /// Plain HTTP requests (the page); default 404.
  std::function<HttpResponse(const HttpRequest&)> http;
  /// Delivery::Latest messages wait in no more than this per connection (~0.3 s of ten subjects'
  /// skeletons): a browser that cannot keep up sees fresh frames at a lower rate, not old ones.
  std::size_t stream_max_buffered_bytes = 256u << 10;
};

/// A message a client published on one of its advertised channels (operator connections only).
struct ClientMessage {
  ConnectionId connection = 0;
  std::string topic;
  std::string encoding;
  std::string schema_name;
  std::string payload;
};

struct FoxgloveServerCounters {
  std::uint64_t connections_opened = 0;
  std::uint64_t connections_open = 0;
  std::uint64_t messages_sent = 0;       ///< message-data frames queued to clients
  std::uint64_t bytes_sent = 0;
  std::uint64_t messages_dropped = 0;    ///< not queued: the client was too far behind
  std::uint64_t client_messages = 0;     ///< accepted from operator connections
  std::uint64_t client_refused = 0;      ///< advertisements and messages from read-only connections
  std::uint64_t protocol_errors = 0;     ///< malformed client input
};

class FoxgloveServer {
 public:
  /// Binds (throws std::runtime_error: address in use, …); start() begins serving.
  explicit FoxgloveServer(FoxgloveServerOptions options);
  ~FoxgloveServer();
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  /// How a channel's messages are kept and dropped.
  enum class Delivery : std::uint8_t {
    Every,   ///< each message (events, session, analysis): dropped only past the hard limit
    Latest,  ///< a stream (skeletons, tf, sensor views) whose next message supersedes this one:
             ///< dropped for a connection with more than stream_max_buffered_bytes waiting
    Latched, ///< Every, and the last message per key is sent to a new subscriber
  };
  /// Adds a channel and advertises it to the open connections.
  foxglove::ChannelId add_channel(foxglove::Channel spec, Delivery delivery = Delivery::Every);
  /// Sends to every subscriber of the channel (cheap when nobody subscribed). `latch_key`
  /// replaces that key's kept message on a latched channel.
  void publish(foxglove::ChannelId channel, std::uint64_t receive_ns, std::string_view payload,
               std::uint64_t latch_key = 0);
  /// Whether any connection subscribes to the channel (to skip encoding for nobody).
  bool has_subscribers(foxglove::ChannelId channel) const;

  void on_client_message(std::function<void(const ClientMessage&)> handler);
  void send_status(ConnectionId connection, foxglove::StatusLevel level, std::string_view message);
  void broadcast_status(foxglove::StatusLevel level, std::string_view message);

  std::uint16_t port() const;
  void start();
  void stop();
  FoxgloveServerCounters counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Constant-time equality (the token check must not leak the token's prefix through timing).
bool token_matches(std::string_view given, std::string_view expected);
/// The `token` parameter of a URL query string ("a=1&token=abc"), percent-decoded; empty if none.
std::string query_token(std::string_view query);

}  // namespace twistmocap::web
