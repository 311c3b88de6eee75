#pragma once
// A blocking WebSocket client for the tests (websocketpp, compiled as C++17 like the server's
// transport): connect, send, receive with a timeout. Plain C++ interface.
#include <chrono>
#include <memory>
#include <optional>
#include <string>

namespace twistmocap::test {

struct WsMessage {
  bool binary = false;
  std::string data;
};

class WsTestClient {
 public:
  WsTestClient();
  ~WsTestClient();
  /// false (and error()) when the handshake fails (e.g. the subprotocol is refused).
  bool connect(const std::string& uri, const std::string& subprotocol, std::chrono::milliseconds timeout,
               const std::string& origin = "");
  void send_text(const std::string& text);
  void send_binary(const std::string& bytes);
  std::optional<WsMessage> receive(std::chrono::milliseconds timeout);
  std::string error() const;
  bool closed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A WebSocket client that sends one text message (a subscribe) and then never reads: a browser
/// tab that cannot keep up. Raw socket: the handshake by hand, one masked frame (RFC 6455 §5.3).
class StalledClient {
 public:
  StalledClient(unsigned short port, const std::string& text);
  ~StalledClient();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One HTTP/1.1 GET over a plain socket: status line, headers and body as received.
std::string http_get(unsigned short port, const std::string& path);

}  // namespace twistmocap::test
