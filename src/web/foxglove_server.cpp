#include "twistmocap/web/foxglove_server.hpp"

#include <chrono>
#include <set>
#include <type_traits>

namespace twistmocap::web {
namespace fg = foxglove;

bool token_matches(std::string_view given, std::string_view expected) {
  if (expected.empty()) return false;
  unsigned diff = given.size() == expected.size() ? 0u : 1u;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const unsigned char g = i < given.size() ? static_cast<unsigned char>(given[i]) : 0;
    diff |= g ^ static_cast<unsigned char>(expected[i]);
  }
  return diff == 0;
}

std::string query_token(std::string_view query) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    if (pair.substr(0, 6) != "token=") continue;
    std::string out;
    const std::string_view v = pair.substr(6);
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (v[i] == '%' && i + 2 < v.size() && hex(v[i + 1]) >= 0 && hex(v[i + 2]) >= 0) {
        out.push_back(static_cast<char>(hex(v[i + 1]) * 16 + hex(v[i + 2])));
        i += 2;
      } else if (v[i] == '+') {
        out.push_back(' ');
      } else {
        out.push_back(v[i]);
      }
    }
    return out;
  }
  return {};
}

namespace {

struct ChannelState {
  fg::Channel spec;
  FoxgloveServer::Delivery delivery = FoxgloveServer::Delivery::Every;
  bool latched() const { return delivery == FoxgloveServer::Delivery::Latched; }
  std::map<std::uint64_t, std::pair<std::uint64_t, std::string>> kept;  // key → (receive_ns, payload)
  std::size_t subscribers = 0;
};

struct Connection {
  bool may_publish = false;
  std::map<fg::SubscriptionId, fg::ChannelId> subscriptions;
  std::map<fg::ClientChannelId, fg::ClientChannel> client_channels;
};

}  // namespace

struct FoxgloveServer::Impl {
  FoxgloveServerOptions options;
  mutable std::mutex mutex;
  std::map<fg::ChannelId, ChannelState> channels;
  fg::ChannelId next_channel = 1;
  std::map<ConnectionId, Connection> connections;
  std::function<void(const ClientMessage&)> handler;
  FoxgloveServerCounters counters;
  std::string session_id;
  std::unique_ptr<WsServer> ws;

  // Callers hold `mutex`.
  void send_data(ConnectionId id, fg::SubscriptionId sub, std::uint64_t ns, std::string_view payload,
                 bool stream = false) {
    const std::string frame = fg::message_data(sub, ns, payload);
    const bool sent = stream ? ws->send_binary_if_below(id, frame.data(), frame.size(), options.stream_max_buffered_bytes)
                             : ws->send_binary(id, frame.data(), frame.size());
    if (sent) {
      ++counters.messages_sent;
      counters.bytes_sent += frame.size();
    } else {
      ++counters.messages_dropped;
    }
  }

  void on_open(ConnectionId id, const std::string& query) {
    std::lock_guard<std::mutex> lock(mutex);
    Connection& c = connections[id];
    c.may_publish = token_matches(query_token(query), options.operator_token);
    ++counters.connections_opened;
    counters.connections_open = connections.size();
    std::map<std::string, std::string> meta = options.metadata;
    meta["operator"] = c.may_publish ? "true" : "false";
    ws->send_text(id, fg::server_info(options.name, {"clientPublish"}, {"json"}, meta, session_id));
    std::vector<fg::Channel> all;
    for (const auto& [cid, ch] : channels) all.push_back(ch.spec);
    ws->send_text(id, fg::advertise(all));
    if (!c.may_publish)
      ws->send_text(id, fg::status(fg::StatusLevel::Info,
                                   "read-only: this connection has no operator token; commands are refused"));
  }

  void on_close(ConnectionId id) {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = connections.find(id);
    if (it == connections.end()) return;
    for (const auto& [sub, cid] : it->second.subscriptions) {
      auto ch = channels.find(cid);
      if (ch != channels.end() && ch->second.subscribers > 0) --ch->second.subscribers;
    }
    connections.erase(it);
    counters.connections_open = connections.size();
  }

  void error(ConnectionId id, const std::string& message) {
    ++counters.protocol_errors;
    ws->send_text(id, fg::status(fg::StatusLevel::Error, message));
  }

  void on_text(ConnectionId id, const std::string& text) {
    fg::ClientOp op;
    try {
      op = fg::parse_client_text(text);
    } catch (const fg::ProtocolError& e) {
      std::lock_guard<std::mutex> lock(mutex);
      error(id, std::string("bad message: ") + e.what());
      return;
    }
    std::lock_guard<std::mutex> lock(mutex);
    auto cit = connections.find(id);
    if (cit == connections.end()) return;
    Connection& c = cit->second;
    std::visit(
        [&](auto& m) {
          using M = std::decay_t<decltype(m)>;
          if constexpr (std::is_same_v<M, fg::Subscribe>) {
            for (const auto& [sub, cid] : m.subscriptions) {
              auto ch = channels.find(cid);
              if (ch == channels.end()) {
                error(id, "subscribe: unknown channel " + std::to_string(cid));
                continue;
              }
              if (c.subscriptions.count(sub)) {
                error(id, "subscribe: subscription id " + std::to_string(sub) + " in use");
                continue;
              }
              c.subscriptions[sub] = cid;
              ++ch->second.subscribers;
              for (const auto& [key, kept] : ch->second.kept) send_data(id, sub, kept.first, kept.second);
            }
          } else if constexpr (std::is_same_v<M, fg::Unsubscribe>) {
            for (fg::SubscriptionId sub : m.ids) {
              auto s = c.subscriptions.find(sub);
              if (s == c.subscriptions.end()) continue;
              auto ch = channels.find(s->second);
              if (ch != channels.end() && ch->second.subscribers > 0) --ch->second.subscribers;
              c.subscriptions.erase(s);
            }
          } else if constexpr (std::is_same_v<M, fg::Advertise>) {
            if (!c.may_publish) {
              ++counters.client_refused;
              ws->send_text(id, fg::status(fg::StatusLevel::Error,
                                           "read-only: publishing needs the operator token (connect with ?token=…)"));
              return;
            }
            for (fg::ClientChannel& ch : m.channels) {
              if (ch.encoding != "json") {
                error(id, "advertise: channel '" + ch.topic + "': encoding '" + ch.encoding +
                              "' not supported (json only)");
                continue;
              }
              c.client_channels[ch.id] = std::move(ch);
            }
          } else if constexpr (std::is_same_v<M, fg::Unadvertise>) {
            for (fg::ClientChannelId cid : m.ids) c.client_channels.erase(cid);
          } else {
            error(id, "'" + m.op + "' is not supported by this server");
          }
        },
        op);
  }

  void on_binary(ConnectionId id, const std::string& bytes) {
    ClientMessage msg;
    std::function<void(const ClientMessage&)> h;
    {
      std::lock_guard<std::mutex> lock(mutex);
      auto cit = connections.find(id);
      if (cit == connections.end()) return;
      Connection& c = cit->second;
      if (!c.may_publish) {
        ++counters.client_refused;
        ws->send_text(id, fg::status(fg::StatusLevel::Error, "read-only: message refused (no operator token)"));
        return;
      }
      fg::ClientMessageData data;
      try {
        data = fg::parse_client_binary(bytes);
      } catch (const fg::ProtocolError& e) {
        error(id, std::string("bad binary message: ") + e.what());
        return;
      }
      auto ch = c.client_channels.find(data.channel);
      if (ch == c.client_channels.end()) {
        error(id, "message on unadvertised client channel " + std::to_string(data.channel));
        return;
      }
      ++counters.client_messages;
      msg = ClientMessage{id, ch->second.topic, ch->second.encoding, ch->second.schema_name, std::move(data.payload)};
      h = handler;
    }
    if (h) h(msg);
  }
};

FoxgloveServer::FoxgloveServer(FoxgloveServerOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  I.options = std::move(options);
  I.options.ws.subprotocol = std::string(fg::kSubprotocol);
  I.session_id = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
  WsServerCallbacks cb;
  cb.on_open = [&I](ConnectionId id, const std::string& query, const std::string&) { I.on_open(id, query); };
  cb.on_close = [&I](ConnectionId id) { I.on_close(id); };
  cb.on_text = [&I](ConnectionId id, const std::string& t) { I.on_text(id, t); };
  cb.on_binary = [&I](ConnectionId id, const std::string& b) { I.on_binary(id, b); };
  cb.on_http = [&I](const HttpRequest& r) { return I.options.http ? I.options.http(r) : HttpResponse{}; };
  I.ws = std::make_unique<WsServer>(I.options.ws, std::move(cb));
}

FoxgloveServer::~FoxgloveServer() { stop(); }

fg::ChannelId FoxgloveServer::add_channel(fg::Channel spec, Delivery delivery) {
  Impl& I = *impl_;
  std::lock_guard<std::mutex> lock(I.mutex);
  spec.id = I.next_channel++;
  ChannelState& ch = I.channels[spec.id];
  ch.spec = std::move(spec);
  ch.delivery = delivery;
  const std::string adv = fg::advertise({ch.spec});
  for (const auto& [id, c] : I.connections) I.ws->send_text(id, adv);
  return ch.spec.id;
}

void FoxgloveServer::publish(fg::ChannelId channel, std::uint64_t receive_ns, std::string_view payload,
                             std::uint64_t latch_key) {
  Impl& I = *impl_;
  std::lock_guard<std::mutex> lock(I.mutex);
  auto ch = I.channels.find(channel);
  if (ch == I.channels.end()) return;
  if (ch->second.latched()) ch->second.kept[latch_key] = {receive_ns, std::string(payload)};
  if (ch->second.subscribers == 0) return;
  const bool stream = ch->second.delivery == Delivery::Latest;
  for (const auto& [id, c] : I.connections)
    for (const auto& [sub, cid] : c.subscriptions)
      if (cid == channel) I.send_data(id, sub, receive_ns, payload, stream);
}

bool FoxgloveServer::has_subscribers(fg::ChannelId channel) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  auto ch = impl_->channels.find(channel);
  return ch != impl_->channels.end() && ch->second.subscribers > 0;
}

void FoxgloveServer::on_client_message(std::function<void(const ClientMessage&)> handler) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->handler = std::move(handler);
}

void FoxgloveServer::send_status(ConnectionId connection, fg::StatusLevel level, std::string_view message) {
  impl_->ws->send_text(connection, fg::status(level, message));
}

void FoxgloveServer::broadcast_status(fg::StatusLevel level, std::string_view message) {
  Impl& I = *impl_;
  std::lock_guard<std::mutex> lock(I.mutex);
  const std::string s = fg::status(level, message);
  for (const auto& [id, c] : I.connections) I.ws->send_text(id, s);
}

std::uint16_t FoxgloveServer::port() const { return impl_->ws->port(); }
void FoxgloveServer::start() { impl_->ws->start(); }
void FoxgloveServer::stop() { impl_->ws->stop(); }

FoxgloveServerCounters FoxgloveServer::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->counters;
}

}  // namespace twistmocap::web
