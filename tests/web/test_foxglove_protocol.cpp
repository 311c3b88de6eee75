// The Foxglove WebSocket protocol's messages against the spec's layouts (docs/spec.md of
// foxglove/ws-protocol): bytes laid out by hand, JSON read back field by field.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "twistmocap/web/foxglove_protocol.hpp"
#include "twistmocap/web/foxglove_server.hpp"

namespace fg = twistmocap::web::foxglove;
using nlohmann::json;

TEST(FoxgloveProtocol, MessageDataIsOpcodeSubscriptionStampPayloadLittleEndian) {
  const std::string m = fg::message_data(0x01020304u, 0x1122334455667788ull, std::string_view("\x00\xff", 2));
  const std::string expected("\x01\x04\x03\x02\x01\x88\x77\x66\x55\x44\x33\x22\x11\x00\xff", 15);
  EXPECT_EQ(m, expected);
}

TEST(FoxgloveProtocol, ServerInfoAdvertiseStatusAreTheSpecsJson) {
  const json info = json::parse(fg::server_info("srv", {"clientPublish"}, {"json"}, {{"operator", "false"}}, "42"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "srv");
  EXPECT_EQ(info["capabilities"], json::array({"clientPublish"}));
  EXPECT_EQ(info["supportedEncodings"], json::array({"json"}));
  EXPECT_EQ(info["metadata"]["operator"], "false");
  EXPECT_EQ(info["sessionId"], "42");

  const json adv = json::parse(fg::advertise({{7, "/t", "cdr", "pkg/msg/T", "int32 a\n", "ros2msg"}}));
  ASSERT_EQ(adv["channels"].size(), 1u);
  EXPECT_EQ(adv["op"], "advertise");
  EXPECT_EQ(adv["channels"][0]["id"], 7);
  EXPECT_EQ(adv["channels"][0]["topic"], "/t");
  EXPECT_EQ(adv["channels"][0]["encoding"], "cdr");
  EXPECT_EQ(adv["channels"][0]["schemaName"], "pkg/msg/T");
  EXPECT_EQ(adv["channels"][0]["schema"], "int32 a\n");
  EXPECT_EQ(adv["channels"][0]["schemaEncoding"], "ros2msg");

  const json st = json::parse(fg::status(fg::StatusLevel::Error, "bad \xff byte"));
  EXPECT_EQ(st["op"], "status");
  EXPECT_EQ(st["level"], 2);
  EXPECT_NE(st["message"].get<std::string>().find("bad"), std::string::npos);  // invalid UTF-8 replaced, no throw
  EXPECT_EQ(json::parse(fg::unadvertise({1, 2}))["channelIds"], json::array({1, 2}));
}

TEST(FoxgloveProtocol, ParsesTheClientOps) {
  const auto sub = std::get<fg::Subscribe>(
      fg::parse_client_text(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":1,"channelId":5}]})"));
  ASSERT_EQ(sub.subscriptions.size(), 2u);
  EXPECT_EQ(sub.subscriptions[1], (std::pair<fg::SubscriptionId, fg::ChannelId>{1, 5}));
  EXPECT_EQ(std::get<fg::Unsubscribe>(fg::parse_client_text(R"({"op":"unsubscribe","subscriptionIds":[0,1]})")).ids,
            (std::vector<std::uint32_t>{0, 1}));
  const auto adv = std::get<fg::Advertise>(fg::parse_client_text(
      R"({"op":"advertise","channels":[{"id":2,"topic":"/twistmocap/command","encoding":"json","schemaName":"C"}]})"));
  ASSERT_EQ(adv.channels.size(), 1u);
  EXPECT_EQ(adv.channels[0].id, 2u);
  EXPECT_EQ(adv.channels[0].topic, "/twistmocap/command");
  EXPECT_EQ(std::get<fg::Unadvertise>(fg::parse_client_text(R"({"op":"unadvertise","channelIds":[2]})")).ids,
            (std::vector<std::uint32_t>{2}));
  EXPECT_EQ(std::get<fg::UnsupportedOp>(fg::parse_client_text(R"({"op":"getParameters","parameterNames":[]})")).op,
            "getParameters");
  const fg::ClientMessageData d = fg::parse_client_binary(std::string("\x01\x02\x00\x00\x00{}", 7));
  EXPECT_EQ(d.channel, 2u);
  EXPECT_EQ(d.payload, "{}");
}

TEST(FoxgloveProtocol, MalformedClientInputIsAProtocolErrorNeverACrash) {
  for (const char* bad : {"", "nope", "[]", "{}", R"({"op":1})", R"({"op":"subscribe"})",
                          R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})",
                          R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})",
                          R"({"op":"subscribe","subscriptions":[3]})", R"({"op":"advertise","channels":[{"id":1}]})",
                          R"({"op":"unsubscribe","subscriptionIds":["a"]})"})
    EXPECT_THROW(fg::parse_client_text(bad), fg::ProtocolError) << bad;
  EXPECT_THROW(fg::parse_client_binary(std::string("\x01\x02\x00", 3)), fg::ProtocolError);
  EXPECT_THROW(fg::parse_client_binary(std::string("\x02\x00\x00\x00\x00", 5)), fg::ProtocolError);
}

TEST(FoxgloveServerAuth, TokenFromTheQueryAndConstantTimeMatch) {
  using twistmocap::web::query_token;
  using twistmocap::web::token_matches;
  EXPECT_EQ(query_token("token=abc"), "abc");
  EXPECT_EQ(query_token("a=1&token=a%2Fb+c&x=2"), "a/b c");
  EXPECT_EQ(query_token("tokens=abc"), "");
  EXPECT_EQ(query_token(""), "");
  EXPECT_TRUE(token_matches("0123456789abcdef", "0123456789abcdef"));
  EXPECT_FALSE(token_matches("0123456789abcdeF", "0123456789abcdef"));
  EXPECT_FALSE(token_matches("0123456789abcde", "0123456789abcdef"));
  EXPECT_FALSE(token_matches("0123456789abcdef0", "0123456789abcdef"));
  EXPECT_FALSE(token_matches("", ""));  // no token configured: nobody is an operator
}
