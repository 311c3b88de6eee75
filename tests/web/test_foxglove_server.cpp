// FoxgloveServer on a real loopback socket, driven by a real WebSocket client: the handshake,
// channels, subscriptions, latched messages, the operator token and bad input.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>

#include <nlohmann/json.hpp>

#include "twistmocap/web/foxglove_server.hpp"
#include "twistmocap/web/static_assets.hpp"
#include "ws_test_client.hpp"

namespace fg = twistmocap::web::foxglove;
using namespace std::chrono_literals;
using nlohmann::json;
using twistmocap::test::WsTestClient;
using twistmocap::web::FoxgloveServer;
using twistmocap::web::FoxgloveServerOptions;

namespace {

constexpr const char* kToken = "0123456789abcdef0123";

struct Fixture {
  std::unique_ptr<FoxgloveServer> server;
  fg::ChannelId data = 0, latched = 0;
  std::mutex mutex;
  std::vector<twistmocap::web::ClientMessage> received;

  Fixture() {
    FoxgloveServerOptions o;
    o.ws.port = 0;
    o.operator_token = kToken;
    o.name = "test";
    server = std::make_unique<FoxgloveServer>(o);
    data = server->add_channel({0, "/data", "json", "D", "{}", "jsonschema"});
    latched = server->add_channel({0, "/latched", "json", "L", "{}", "jsonschema"}, FoxgloveServer::Delivery::Latched);
    server->on_client_message([this](const twistmocap::web::ClientMessage& m) {
      std::lock_guard<std::mutex> l(mutex);
      received.push_back(m);
    });
    server->start();
  }
  std::string uri(const std::string& query = "") const {
    return "ws://127.0.0.1:" + std::to_string(server->port()) + "/" + query;
  }
};

json next_json(WsTestClient& c, const std::string& op) {
  for (int i = 0; i < 20; ++i) {
    auto m = c.receive(2s);
    if (!m) break;
    if (m->binary) continue;
    json j = json::parse(m->data);
    if (j["op"] == op) return j;
  }
  return json();
}

std::optional<std::string> next_binary(WsTestClient& c) {
  for (int i = 0; i < 20; ++i) {
    auto m = c.receive(2s);
    if (!m) return std::nullopt;
    if (m->binary) return m->data;
  }
  return std::nullopt;
}

std::string client_message(std::uint32_t channel, const std::string& payload) {
  std::string b(1, '\x01');
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((channel >> (8 * i)) & 0xFF));
  return b + payload;
}

}  // namespace

TEST(FoxgloveServer, RefusesAClientWithoutTheSubprotocol) {
  Fixture f;
  WsTestClient c;
  EXPECT_FALSE(c.connect(f.uri(), "", 2s));
  WsTestClient other;
  EXPECT_FALSE(other.connect(f.uri(), "some.other.v1", 2s));
}

TEST(FoxgloveServer, RefusesAForeignWebPageButNotThePageItselfNorNativeClients) {
  Fixture f;
  const std::string own = "http://127.0.0.1:" + std::to_string(f.server->port());
  WsTestClient evil;
  EXPECT_FALSE(evil.connect(f.uri(), "foxglove.websocket.v1", 2s, "http://evil.example"));
  EXPECT_NE(evil.error().find("403"), std::string::npos) << evil.error();
  WsTestClient page;
  EXPECT_TRUE(page.connect(f.uri(), "foxglove.websocket.v1", 2s, own)) << page.error();
  WsTestClient native;  // no Origin header
  EXPECT_TRUE(native.connect(f.uri(), "foxglove.websocket.v1", 2s)) << native.error();
}

TEST(FoxgloveServer, OriginRule) {
  using twistmocap::web::origin_allowed;
  EXPECT_TRUE(origin_allowed("", "127.0.0.1:8765", {}));
  EXPECT_TRUE(origin_allowed("http://127.0.0.1:8765", "127.0.0.1:8765", {}));
  EXPECT_FALSE(origin_allowed("http://127.0.0.1:9999", "127.0.0.1:8765", {}));
  EXPECT_FALSE(origin_allowed("http://127.0.0.1:8765.evil.example", "127.0.0.1:8765", {}));
  EXPECT_FALSE(origin_allowed("null", "127.0.0.1:8765", {}));
  EXPECT_TRUE(origin_allowed("https://app.foxglove.dev", "127.0.0.1:8765", {"https://app.foxglove.dev"}));
  EXPECT_FALSE(origin_allowed("https://app.foxglove.dev.evil", "127.0.0.1:8765", {"https://app.foxglove.dev"}));
}

TEST(FoxgloveServer, ServerInfoAdvertiseSubscribeAndMessageData) {
  Fixture f;
  WsTestClient c;
  ASSERT_TRUE(c.connect(f.uri(), "foxglove.websocket.v1", 2s)) << c.error();
  const json info = next_json(c, "serverInfo");
  EXPECT_EQ(info["metadata"]["operator"], "false");
  const json adv = next_json(c, "advertise");
  ASSERT_EQ(adv["channels"].size(), 2u);
  EXPECT_EQ(adv["channels"][0]["topic"], "/data");
  // Nothing arrives before subscribing; then exactly the payload with subscription id and stamp.
  f.server->publish(f.data, 5, "{\"before\":1}");
  c.send_text(json{{"op", "subscribe"}, {"subscriptions", {{{"id", 9}, {"channelId", f.data}}}}}.dump());
  for (int i = 0; i < 100 && !f.server->has_subscribers(f.data); ++i) std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(f.server->has_subscribers(f.data));
  f.server->publish(f.data, 0x0102030405060708ull, "{\"x\":1}");
  const auto bin = next_binary(c);
  ASSERT_TRUE(bin);
  EXPECT_EQ(*bin, fg::message_data(9, 0x0102030405060708ull, "{\"x\":1}"));
  // Unsubscribed: no more data.
  c.send_text(R"({"op":"unsubscribe","subscriptionIds":[9]})");
  for (int i = 0; i < 100 && f.server->has_subscribers(f.data); ++i) std::this_thread::sleep_for(10ms);
  EXPECT_FALSE(f.server->has_subscribers(f.data));
}

TEST(FoxgloveServer, LatchedChannelSendsTheLastMessagePerKeyAtSubscribe) {
  Fixture f;
  f.server->publish(f.latched, 1, "a1", 1);
  f.server->publish(f.latched, 2, "a2", 1);  // replaces key 1
  f.server->publish(f.latched, 3, "b1", 2);
  WsTestClient c;
  ASSERT_TRUE(c.connect(f.uri(), "foxglove.websocket.v1", 2s));
  c.send_text(json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", f.latched}}}}}.dump());
  std::set<std::string> got;
  for (int i = 0; i < 2; ++i) {
    const auto b = next_binary(c);
    ASSERT_TRUE(b);
    got.insert(b->substr(13));
  }
  EXPECT_EQ(got, (std::set<std::string>{"a2", "b1"}));
}

TEST(FoxgloveServer, OnlyTheOperatorTokenMayPublish) {
  Fixture f;
  const std::string adv = R"({"op":"advertise","channels":[{"id":4,"topic":"/twistmocap/command","encoding":"json","schemaName":"C"}]})";
  {
    WsTestClient ro;
    ASSERT_TRUE(ro.connect(f.uri("?token=wrong-token-000000"), "foxglove.websocket.v1", 2s));
    EXPECT_EQ(next_json(ro, "serverInfo")["metadata"]["operator"], "false");
    ro.send_text(adv);
    json st;
    for (int i = 0; i < 5; ++i) {
      st = next_json(ro, "status");
      if (st.is_object() && st["level"] == 2) break;
    }
    ASSERT_TRUE(st.is_object());
    EXPECT_EQ(st["message"].get<std::string>().rfind("read-only:", 0), 0u);
    ro.send_binary(client_message(4, R"({"subject_id":1})"));
    std::this_thread::sleep_for(200ms);
  }
  EXPECT_TRUE(f.received.empty());
  EXPECT_GE(f.server->counters().client_refused, 2u);

  WsTestClient op;
  ASSERT_TRUE(op.connect(f.uri(std::string("?token=") + kToken), "foxglove.websocket.v1", 2s));
  EXPECT_EQ(next_json(op, "serverInfo")["metadata"]["operator"], "true");
  op.send_text(adv);
  op.send_binary(client_message(4, R"({"subject_id":1})"));
  for (int i = 0; i < 200; ++i) {
    {
      std::lock_guard<std::mutex> l(f.mutex);
      if (!f.received.empty()) break;
    }
    std::this_thread::sleep_for(10ms);
  }
  std::lock_guard<std::mutex> l(f.mutex);
  ASSERT_EQ(f.received.size(), 1u);
  EXPECT_EQ(f.received[0].topic, "/twistmocap/command");
  EXPECT_EQ(f.received[0].encoding, "json");
  EXPECT_EQ(f.received[0].payload, R"({"subject_id":1})");
}

TEST(FoxgloveServer, BadInputGetsAnErrorStatusAndTheConnectionLives) {
  Fixture f;
  WsTestClient c;
  ASSERT_TRUE(c.connect(f.uri(std::string("?token=") + kToken), "foxglove.websocket.v1", 2s));
  for (const char* bad : {"not json", R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":999}]})",
                          R"({"op":"getParameters","parameterNames":[]})"}) {
    c.send_text(bad);
    json st;
    for (int i = 0; i < 5; ++i) {
      st = next_json(c, "status");
      if (st.is_object() && st["level"] == 2) break;
    }
    ASSERT_TRUE(st.is_object()) << bad;
    EXPECT_EQ(st["level"], 2) << bad;
  }
  for (const std::string& bad : {std::string("\x01\x07", 2) /* short */, client_message(77, "{}") /* unadvertised */}) {
    c.send_binary(bad);
    json st;
    for (int i = 0; i < 5; ++i) {
      st = next_json(c, "status");
      if (st.is_object() && st["level"] == 2) break;
    }
    ASSERT_TRUE(st.is_object());
    EXPECT_EQ(st["level"], 2);
  }
  EXPECT_FALSE(c.closed());
  EXPECT_EQ(f.server->counters().protocol_errors, 5u);
  f.server->publish(f.data, 1, "x");  // still serving
}

TEST(FoxgloveServer, ServesEmbeddedFilesWithAContentSecurityPolicyOverHttp) {
  static const twistmocap::web::StaticAsset assets[] = {{"/index.html", "text/html; charset=utf-8", "<html>hi</html>"},
                                                        {"/app.js", "text/javascript; charset=utf-8", "let a=1;"}};
  FoxgloveServerOptions o;
  o.ws.port = 0;
  o.http = [](const twistmocap::web::HttpRequest& r) { return twistmocap::web::serve_asset(r, assets); };
  FoxgloveServer s(o);
  s.start();
  const std::string index = twistmocap::test::http_get(s.port(), "/");
  EXPECT_NE(index.find("200"), std::string::npos);
  EXPECT_NE(index.find("<html>hi</html>"), std::string::npos);
  EXPECT_NE(index.find("Content-Security-Policy: default-src 'self'"), std::string::npos);
  const std::string js = twistmocap::test::http_get(s.port(), "/app.js?v=1");
  EXPECT_NE(js.find("text/javascript"), std::string::npos);
  EXPECT_NE(js.find("let a=1;"), std::string::npos);
  EXPECT_NE(twistmocap::test::http_get(s.port(), "/../etc/passwd").find("404"), std::string::npos);
  EXPECT_NE(twistmocap::test::http_get(s.port(), "/healthz").find("ok"), std::string::npos);
}


TEST(FoxgloveServer, AStalledClientLosesStreamFramesNotEventsAndTheServerStaysBounded) {
  FoxgloveServerOptions o;
  o.ws.port = 0;
  FoxgloveServer s(o);
  const auto stream = s.add_channel({0, "/stream", "json", "S", "{}", "jsonschema"}, FoxgloveServer::Delivery::Latest);
  const auto events = s.add_channel({0, "/events", "json", "E", "{}", "jsonschema"});
  s.start();
  twistmocap::test::StalledClient stalled(s.port(), json{{"op", "subscribe"},
                                       {"subscriptions", {{{"id", 1}, {"channelId", stream}}, {{"id", 2}, {"channelId", events}}}}}
                                      .dump());
  for (int i = 0; i < 200 && !(s.has_subscribers(stream) && s.has_subscribers(events)); ++i) std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(s.has_subscribers(stream) && s.has_subscribers(events));
  const std::string frame(10'000, 'x');
  for (int i = 0; i < 300; ++i) s.publish(stream, static_cast<std::uint64_t>(i), frame);  // 3 MB, never read
  const auto after_stream = s.counters();
  EXPECT_GT(after_stream.messages_dropped, 0u);
  // What stayed queued: the socket buffers plus at most the stream limit and one frame.
  EXPECT_LE(after_stream.bytes_sent, (1u << 20) + o.stream_max_buffered_bytes + 2 * frame.size());
  s.publish(events, 1, "{\"kind\":\"calibration\"}");  // an event still goes out: not superseded
  EXPECT_EQ(s.counters().messages_sent, after_stream.messages_sent + 1);
  EXPECT_EQ(s.counters().messages_dropped, after_stream.messages_dropped);
}
