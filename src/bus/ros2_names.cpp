#include "twistmocap/bus/ros2_names.hpp"

#include <cctype>
#include <cstdlib>
#include <string>

#include "twistmocap/bus/error.hpp"

namespace twistmocap::bus {

namespace {
bool token_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

[[noreturn]] void bad(std::string_view what, std::string_view name, std::size_t at, std::string_view why) {
  throw BusError(std::string(what) + " '" + std::string(name) + "': " + std::string(why) + " at position " +
                 std::to_string(at + 1));
}
}  // namespace

void validate_ros2_name(std::string_view name, std::string_view what) {
  if (name.empty()) throw BusError(std::string(what) + " is empty");
  if (name.front() != '/') bad(what, name, 0, "must start with '/'");
  if (name == "/") return;
  if (name.back() == '/') bad(what, name, name.size() - 1, "must not end with '/'");
  bool token_start = true;
  for (std::size_t i = 1; i < name.size(); ++i) {
    const char c = name[i];
    if (c == '/') {
      if (token_start) bad(what, name, i, "empty token ('//')");
      token_start = true;
      continue;
    }
    if (!token_char(c)) bad(what, name, i, std::string("character '") + c + "' not allowed (letters, digits, '_')");
    if (token_start && std::isdigit(static_cast<unsigned char>(c))) bad(what, name, i, "a token must not start with a digit");
    token_start = false;
  }
}

std::string ros2_join(std::string_view ros_namespace, std::string_view relative_name) {
  validate_ros2_name(ros_namespace, "ROS namespace");
  std::string out(ros_namespace);
  if (out != "/") out += '/';
  out += relative_name;
  validate_ros2_name(out, "ROS topic");
  return out;
}

std::string ros2_dds_topic(std::string_view ros_topic) {
  validate_ros2_name(ros_topic, "ROS topic");
  if (ros_topic == "/") throw BusError("ROS topic '/' is a namespace, not a topic");
  return "rt" + std::string(ros_topic);
}

std::string ros2_frame_prefix(std::string_view ros_namespace) {
  validate_ros2_name(ros_namespace, "ROS namespace");
  if (ros_namespace == "/") return "";
  return std::string(ros_namespace.substr(1)) + "/";
}

std::optional<int> ros_domain_id_from_environment() {
  const char* env = std::getenv("ROS_DOMAIN_ID");
  if (env == nullptr || *env == '\0') return std::nullopt;
  const std::string text(env);
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || v < 0 || v > 232)
    throw BusError("ROS_DOMAIN_ID '" + text + "' is not a domain id 0..232");
  return static_cast<int>(v);
}

}  // namespace twistmocap::bus
