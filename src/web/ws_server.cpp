// WsServer on websocketpp + standalone asio. Compiled as C++17 (see ws_server.hpp): nothing of
// websocketpp leaks out of this file.
#include "twistmocap/web/ws_server.hpp"

#ifndef ASIO_STANDALONE
#define ASIO_STANDALONE
#endif
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace twistmocap::web {
namespace {

// No websocketpp logging: the dashboard reports what matters itself.
struct Config : websocketpp::config::asio {
  static const websocketpp::log::level elog_level = websocketpp::log::elevel::none;
  static const websocketpp::log::level alog_level = websocketpp::log::alevel::none;
  // A client message is a command (tens of bytes); refuse anything large.
  static const size_t max_message_size = 1u << 20;
};
using Server = websocketpp::server<Config>;
using Hdl = websocketpp::connection_hdl;

}  // namespace

bool origin_allowed(const std::string& origin, const std::string& host, const std::vector<std::string>& allowed) {
  if (origin.empty()) return true;
  if (!host.empty() && (origin == "http://" + host || origin == "https://" + host)) return true;
  for (const std::string& a : allowed)
    if (origin == a) return true;
  return false;
}

struct WsServer::Impl {
  WsServerOptions options;
  WsServerCallbacks callbacks;
  asio::io_context io;
  Server server;
  std::thread thread;
  mutable std::mutex mutex;
  std::map<ConnectionId, Hdl> by_id;
  std::map<Hdl, ConnectionId, std::owner_less<Hdl>> by_hdl;
  ConnectionId next_id = 1;
  bool stopped = false;

  Server::connection_ptr connection(ConnectionId id) const {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = by_id.find(id);
    if (it == by_id.end()) return nullptr;
    std::error_code ec;
    auto con = const_cast<Server&>(server).get_con_from_hdl(it->second, ec);
    return ec ? nullptr : con;
  }
  ConnectionId id_of(const Hdl& h) const {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = by_hdl.find(h);
    return it == by_hdl.end() ? 0 : it->second;
  }
};

WsServer::WsServer(WsServerOptions options, WsServerCallbacks callbacks) : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  I.options = std::move(options);
  I.callbacks = std::move(callbacks);
  I.server.init_asio(&I.io);
  I.server.set_reuse_addr(true);
  I.server.set_max_message_size(Config::max_message_size);

  // After accept (the socket-init handler runs before the socket is open).
  I.server.set_tcp_pre_init_handler([&I](Hdl h) {
    std::error_code ec;
    auto con = I.server.get_con_from_hdl(h, ec);
    if (ec) return;
    auto& socket = con->get_raw_socket();
    socket.set_option(asio::ip::tcp::no_delay(true), ec);  // a frame is one small message: no Nagle wait
    if (I.options.socket_send_buffer_bytes > 0)
      socket.set_option(asio::socket_base::send_buffer_size(static_cast<int>(I.options.socket_send_buffer_bytes)), ec);
  });
  I.server.set_validate_handler([&I](Hdl h) {
    auto con = I.server.get_con_from_hdl(h);
    const std::string origin = con->get_request_header("Origin");
    if (!origin_allowed(origin, con->get_request_header("Host"), I.options.allowed_origins)) {
      con->set_status(websocketpp::http::status_code::forbidden);
      con->set_body("WebSocket from origin " + origin + " refused (twistmocap dashboard --allow-origin)\n");
      return false;
    }
    if (I.options.subprotocol.empty()) return true;
    for (const std::string& p : con->get_requested_subprotocols()) {
      if (p == I.options.subprotocol) {
        con->select_subprotocol(p);
        return true;
      }
    }
    con->set_status(websocketpp::http::status_code::bad_request);
    con->set_body("WebSocket subprotocol " + I.options.subprotocol + " required\n");
    return false;
  });
  I.server.set_open_handler([&I](Hdl h) {
    auto con = I.server.get_con_from_hdl(h);
    ConnectionId id = 0;
    {
      std::lock_guard<std::mutex> lock(I.mutex);
      id = I.next_id++;
      I.by_id[id] = h;
      I.by_hdl[h] = id;
    }
    std::string query;
    if (auto uri = con->get_uri()) query = uri->get_query();
    if (I.callbacks.on_open) I.callbacks.on_open(id, query, con->get_remote_endpoint());
  });
  auto closed = [&I](Hdl h) {
    ConnectionId id = 0;
    {
      std::lock_guard<std::mutex> lock(I.mutex);
      auto it = I.by_hdl.find(h);
      if (it == I.by_hdl.end()) return;
      id = it->second;
      I.by_hdl.erase(it);
      I.by_id.erase(id);
    }
    if (I.callbacks.on_close) I.callbacks.on_close(id);
  };
  I.server.set_close_handler(closed);
  I.server.set_fail_handler(closed);
  I.server.set_message_handler([&I](Hdl h, Server::message_ptr msg) {
    const ConnectionId id = I.id_of(h);
    if (id == 0) return;
    if (msg->get_opcode() == websocketpp::frame::opcode::text) {
      if (I.callbacks.on_text) I.callbacks.on_text(id, msg->get_payload());
    } else if (msg->get_opcode() == websocketpp::frame::opcode::binary) {
      if (I.callbacks.on_binary) I.callbacks.on_binary(id, msg->get_payload());
    }
  });
  I.server.set_http_handler([&I](Hdl h) {
    auto con = I.server.get_con_from_hdl(h);
    HttpRequest req;
    req.method = con->get_request().get_method();
    const std::string& resource = con->get_resource();
    const auto q = resource.find('?');
    req.path = resource.substr(0, q);
    if (q != std::string::npos) req.query = resource.substr(q + 1);
    HttpResponse res;
    if (I.callbacks.on_http) res = I.callbacks.on_http(req);
    con->set_status(static_cast<websocketpp::http::status_code::value>(res.status));
    con->replace_header("Content-Type", res.content_type);
    for (const auto& [k, v] : res.headers) con->replace_header(k, v);
    con->set_body(res.body);
  });

  std::error_code ec;
  const asio::ip::address address = asio::ip::make_address(I.options.bind_address, ec);
  if (ec) throw std::invalid_argument("bad bind address '" + I.options.bind_address + "': " + ec.message());
  I.server.listen(asio::ip::tcp::endpoint(address, I.options.port), ec);
  if (ec)
    throw std::runtime_error("cannot listen on " + I.options.bind_address + ":" + std::to_string(I.options.port) +
                             ": " + ec.message());
  I.server.start_accept(ec);
  if (ec) throw std::runtime_error("cannot accept connections: " + ec.message());
}

WsServer::~WsServer() { stop(); }

std::uint16_t WsServer::port() const {
  std::error_code ec;
  const auto ep = impl_->server.get_local_endpoint(ec);
  return ec ? 0 : ep.port();
}

void WsServer::start() {
  Impl& I = *impl_;
  if (I.thread.joinable()) return;
  I.thread = std::thread([&I] {
    try {
      I.server.run();
    } catch (const std::exception&) {
      // A handler threw: the server stops; stop() still joins.
    }
  });
}

void WsServer::stop() {
  Impl& I = *impl_;
  {
    std::lock_guard<std::mutex> lock(I.mutex);
    if (I.stopped) return;
    I.stopped = true;
  }
  // On the I/O thread: stop accepting, close every connection, then let run() return.
  asio::post(I.io, [&I] {
    std::error_code ec;
    I.server.stop_listening(ec);
    std::vector<Hdl> hdls;
    {
      std::lock_guard<std::mutex> lock(I.mutex);
      for (const auto& [id, h] : I.by_id) hdls.push_back(h);
    }
    for (const Hdl& h : hdls) I.server.close(h, websocketpp::close::status::going_away, "server stopping", ec);
  });
  if (I.thread.joinable()) {
    // Give the close handshakes a moment, then stop the loop whatever the clients do.
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    I.io.stop();
    I.thread.join();
  }
}

bool WsServer::send_text(ConnectionId id, const std::string& text) {
  auto con = impl_->connection(id);
  if (!con) return false;
  if (con->get_buffered_amount() > impl_->options.max_buffered_bytes) return false;
  return !con->send(text, websocketpp::frame::opcode::text);
}

bool WsServer::send_binary(ConnectionId id, const void* data, std::size_t size) {
  auto con = impl_->connection(id);
  if (!con) return false;
  if (con->get_buffered_amount() > impl_->options.max_buffered_bytes) return false;
  return !con->send(data, size, websocketpp::frame::opcode::binary);
}

bool WsServer::send_binary_if_below(ConnectionId id, const void* data, std::size_t size, std::size_t max_buffered) {
  auto con = impl_->connection(id);
  if (!con) return false;
  if (con->get_buffered_amount() > std::min(max_buffered, impl_->options.max_buffered_bytes)) return false;
  return !con->send(data, size, websocketpp::frame::opcode::binary);
}

std::size_t WsServer::buffered_bytes(ConnectionId id) const {
  auto con = impl_->connection(id);
  return con ? con->get_buffered_amount() : 0;
}

void WsServer::close(ConnectionId id, const std::string& reason) {
  auto con = impl_->connection(id);
  if (!con) return;
  std::error_code ec;
  con->close(websocketpp::close::status::policy_violation, reason, ec);
}

}  // namespace twistmocap::web
