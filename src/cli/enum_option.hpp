#pragma once
// An option whose value is one of a few names, stored as an enum: `--help` lists the names and
// the default, a bad value fails at parse time with "--x: y not in {a,b}" (exit 2), and the
// command reads a typed value (no string compares after parsing).

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

namespace twistmocap::cli {

template <class E>
struct EnumName {
  std::string_view name;
  E value;
  bool listed = true;  ///< false: an alias, accepted but not shown in --help
};

/// Restricts `option` to the names of `table` (case-insensitive) and maps them to their enum
/// values; Value is E or std::optional<E>. Shows `shown_default` as the default when given.
template <class Table>
CLI::Option* enum_names(CLI::Option* option, const Table& table, std::string_view shown_default = {}) {
  std::vector<std::string> accepted;
  std::vector<std::pair<std::string, std::string>> to_value;
  std::string listed;
  for (const auto& e : table) {
    accepted.emplace_back(e.name);
    to_value.emplace_back(std::string(e.name), std::to_string(static_cast<long long>(e.value)));
    if (e.listed) listed += (listed.empty() ? "" : ",") + std::string(e.name);
  }
  // transform() puts each validator first: the membership check runs before the mapping.
  option->transform(CLI::CheckedTransformer(to_value).description(""));
  option->transform(CLI::IsMember(accepted, CLI::ignore_case).description("{" + listed + "}"));
  option->type_name("TEXT");
  if (!shown_default.empty()) option->default_str(std::string(shown_default));
  return option;
}

/// The listed names of a table, "a, b, c", for help texts and messages.
template <class Table>
std::string joined_names(const Table& table, std::string_view separator = ", ") {
  std::string s;
  for (const auto& e : table)
    if (e.listed) s += (s.empty() ? "" : std::string(separator)) + std::string(e.name);
  return s;
}

}  // namespace twistmocap::cli
