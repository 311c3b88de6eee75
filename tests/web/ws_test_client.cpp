#include "ws_test_client.hpp"

#ifndef ASIO_STANDALONE
#define ASIO_STANDALONE
#endif
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

namespace twistmocap::test {
namespace {
struct Config : websocketpp::config::asio_client {
  static const websocketpp::log::level elog_level = websocketpp::log::elevel::none;
  static const websocketpp::log::level alog_level = websocketpp::log::alevel::none;
};
using Client = websocketpp::client<Config>;
}  // namespace

struct WsTestClient::Impl {
  Client client;
  std::thread thread;
  websocketpp::connection_hdl hdl;
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<WsMessage> inbox;
  bool open = false, failed = false, closed = false;
  std::string error;
};

WsTestClient::WsTestClient() : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  I.client.init_asio();
  I.client.set_open_handler([&I](websocketpp::connection_hdl) {
    std::lock_guard<std::mutex> l(I.mutex);
    I.open = true;
    I.cv.notify_all();
  });
  I.client.set_fail_handler([&I](websocketpp::connection_hdl h) {
    std::lock_guard<std::mutex> l(I.mutex);
    I.failed = true;
    auto con = I.client.get_con_from_hdl(h);
    I.error = con->get_ec().message() + " (HTTP " + std::to_string(con->get_response_code()) + ")";
    I.cv.notify_all();
  });
  I.client.set_close_handler([&I](websocketpp::connection_hdl) {
    std::lock_guard<std::mutex> l(I.mutex);
    I.closed = true;
    I.cv.notify_all();
  });
  I.client.set_message_handler([&I](websocketpp::connection_hdl, Client::message_ptr m) {
    std::lock_guard<std::mutex> l(I.mutex);
    I.inbox.push_back({m->get_opcode() == websocketpp::frame::opcode::binary, m->get_payload()});
    I.cv.notify_all();
  });
}

WsTestClient::~WsTestClient() {
  Impl& I = *impl_;
  if (I.open && !I.closed) {
    std::error_code ec;
    I.client.close(I.hdl, websocketpp::close::status::normal, "", ec);
  }
  I.client.stop();
  if (I.thread.joinable()) I.thread.join();
}

bool WsTestClient::connect(const std::string& uri, const std::string& subprotocol, std::chrono::milliseconds timeout,
                           const std::string& origin) {
  Impl& I = *impl_;
  std::error_code ec;
  auto con = I.client.get_connection(uri, ec);
  if (ec) {
    I.error = ec.message();
    return false;
  }
  if (!subprotocol.empty()) con->add_subprotocol(subprotocol);
  if (!origin.empty()) con->replace_header("Origin", origin);
  I.hdl = con->get_handle();
  I.client.connect(con);
  I.thread = std::thread([&I] { I.client.run(); });
  std::unique_lock<std::mutex> l(I.mutex);
  I.cv.wait_for(l, timeout, [&I] { return I.open || I.failed; });
  return I.open;
}

void WsTestClient::send_text(const std::string& text) {
  std::error_code ec;
  impl_->client.send(impl_->hdl, text, websocketpp::frame::opcode::text, ec);
}

void WsTestClient::send_binary(const std::string& bytes) {
  std::error_code ec;
  impl_->client.send(impl_->hdl, bytes.data(), bytes.size(), websocketpp::frame::opcode::binary, ec);
}

std::optional<WsMessage> WsTestClient::receive(std::chrono::milliseconds timeout) {
  Impl& I = *impl_;
  std::unique_lock<std::mutex> l(I.mutex);
  if (!I.cv.wait_for(l, timeout, [&I] { return !I.inbox.empty(); })) return std::nullopt;
  WsMessage m = std::move(I.inbox.front());
  I.inbox.pop_front();
  return m;
}

std::string WsTestClient::error() const { return impl_->error; }
bool WsTestClient::closed() const {
  std::lock_guard<std::mutex> l(impl_->mutex);
  return impl_->closed;
}

struct StalledClient::Impl {
  asio::io_context io;
  asio::ip::tcp::socket socket{io};
};

StalledClient::StalledClient(unsigned short port, const std::string& text) : impl_(std::make_unique<Impl>()) {
  auto& socket = impl_->socket;
  socket.open(asio::ip::tcp::v4());
  socket.set_option(asio::socket_base::receive_buffer_size(4096));  // before connect: the window stays small
  socket.connect(asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  const std::string req =
      "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
      "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n";
  asio::write(socket, asio::buffer(req));
  asio::streambuf head;
  asio::read_until(socket, head, "\r\n\r\n");
  std::string frame(1, static_cast<char>(0x81));
  const std::size_t n = text.size();
  if (n < 126) {
    frame.push_back(static_cast<char>(0x80 | n));
  } else {
    frame.push_back(static_cast<char>(0x80 | 126));
    frame.push_back(static_cast<char>(n >> 8));
    frame.push_back(static_cast<char>(n & 0xFF));
  }
  const char mask[4] = {0x11, 0x22, 0x33, 0x44};
  frame.append(mask, 4);
  for (std::size_t i = 0; i < n; ++i) frame.push_back(static_cast<char>(text[i] ^ mask[i % 4]));
  asio::write(socket, asio::buffer(frame));
}

StalledClient::~StalledClient() = default;

std::string http_get(unsigned short port, const std::string& path) {
  asio::io_context io;
  asio::ip::tcp::socket s(io);
  s.connect(asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  const std::string req = "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  asio::write(s, asio::buffer(req));
  std::string out;
  std::error_code ec;
  char buf[4096];
  for (;;) {
    const std::size_t n = s.read_some(asio::buffer(buf), ec);
    out.append(buf, n);
    if (ec) break;
  }
  return out;
}

}  // namespace twistmocap::test
