#pragma once
// One TCP port serving HTTP (the dashboard's page) and WebSocket (its data), vendor-free and
// protocol-free: the Foxglove protocol sits on top (foxglove_server.hpp).
//
// Built on websocketpp 0.8 + standalone asio (Debian's libwebsocketpp-dev, libasio-dev), the
// pair foxglove_bridge uses. Debian's websocketpp headers do not compile as C++20 (template-id
// constructors), so they are confined to ws_server.cpp, compiled as C++17; this header is
// plain C++ of either standard and holds no websocketpp type.
//
// Threading: one I/O thread (start() … stop()) runs every callback, one at a time. send_*()
// and close() may be called from any thread. A connection whose unsent bytes exceed
// max_buffered_bytes gets no more data messages (send_* returns false): a slow browser tab
// loses frames instead of growing the server's memory without bound.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace twistmocap::web {

using ConnectionId = std::uint64_t;

struct HttpRequest {
  std::string method;  ///< "GET", …
  std::string path;    ///< without the query
  std::string query;   ///< after '?', undecoded
};
struct HttpResponse {
  int status = 404;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

struct WsServerOptions {
  std::string bind_address = "127.0.0.1";  ///< IPv4/IPv6 literal; loopback by default
  std::uint16_t port = 8765;               ///< 0: any free port (port() tells)
  std::string subprotocol;                 ///< required WebSocket subprotocol ("" = none)
  std::size_t max_buffered_bytes = 8u << 20;
  /// Kernel send buffer per connection (SO_SNDBUF; 0: the kernel's autotuning, which lets a
  /// lagging browser queue megabytes — seconds of frames — in the socket before the server
  /// notices). Small, so that back-pressure reaches the server while the data is still fresh.
  std::size_t socket_send_buffer_bytes = 128u << 10;
  /// Browsers send Origin with every WebSocket handshake and enforce no same-origin rule on it, so
  /// any web page open in the clinic's browser could read the stream from 127.0.0.1 unless the
  /// server checks. Accepted: no Origin (native clients: Foxglove desktop, scripts), the page's own
  /// origin (Origin's host:port equals the request's Host), and these (e.g.
  /// "https://app.foxglove.dev"). Anything else gets 403.
  std::vector<std::string> allowed_origins;
};

/// The rule above, as a pure function (tests).
bool origin_allowed(const std::string& origin, const std::string& host, const std::vector<std::string>& allowed);

struct WsServerCallbacks {
  /// A WebSocket client connected; `query` is the upgrade request's query string.
  std::function<void(ConnectionId, const std::string& query, const std::string& remote)> on_open;
  std::function<void(ConnectionId)> on_close;
  std::function<void(ConnectionId, const std::string&)> on_text;
  std::function<void(ConnectionId, const std::string&)> on_binary;  ///< bytes in a string
  std::function<HttpResponse(const HttpRequest&)> on_http;
};

class WsServer {
 public:
  /// Binds and listens: std::invalid_argument for a malformed address, std::runtime_error when
  /// listening fails (address in use, not ours).
  WsServer(WsServerOptions options, WsServerCallbacks callbacks);
  ~WsServer();  ///< stop()s
  WsServer(const WsServer&) = delete;
  WsServer& operator=(const WsServer&) = delete;

  std::uint16_t port() const;
  void start();  ///< the I/O thread
  void stop();   ///< closes every connection, joins the thread; idempotent

  bool send_text(ConnectionId id, const std::string& text);
  bool send_binary(ConnectionId id, const void* data, std::size_t size);
  /// As send_binary, but dropped (false) once `max_buffered` bytes are waiting: for a stream whose
  /// next message supersedes this one.
  bool send_binary_if_below(ConnectionId id, const void* data, std::size_t size, std::size_t max_buffered);
  /// Unsent bytes of the connection (0 if gone).
  std::size_t buffered_bytes(ConnectionId id) const;
  void close(ConnectionId id, const std::string& reason);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace twistmocap::web
