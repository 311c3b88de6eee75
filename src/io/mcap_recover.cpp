// recover_mcap: a file cut short (a killed recorder) rewritten whole, with summary and index.
#include "twistmocap/io/mcap_reader.hpp"
#include "twistmocap/io/mcap_writer.hpp"

namespace twistmocap::io {

std::uint64_t recover_mcap(const std::string& in, const std::string& out) {
  const McapReader reader(in);
  McapWriterOptions options;
  options.profile = reader.profile();
  options.library = reader.library();
  McapWriter writer(out, options);
  // Our writer numbers schemas 1, 2, … and channels 0, 1, …; another writer's ids may have gaps.
  std::map<std::uint16_t, std::uint16_t> schema_ids{{0, 0}};
  for (const auto& [id, schema] : reader.schemas()) schema_ids[id] = writer.add_schema(schema);
  std::map<std::uint16_t, std::uint16_t> channel_ids;
  for (const auto& [id, channel] : reader.channels()) {
    McapChannel c = channel;
    const auto s = schema_ids.find(c.schema_id);
    c.schema_id = s == schema_ids.end() ? 0 : s->second;
    channel_ids[id] = writer.add_channel(c);
  }
  for (const auto& md : reader.metadata()) writer.write_metadata(md.name, md.values);
  for (const auto& a : reader.attachments()) writer.write_attachment(a.name, a.media_type, a.log_time_ns, a.data);
  reader.for_each_message([&](const McapMessage& m) {
    const auto c = channel_ids.find(m.channel_id);
    if (c == channel_ids.end()) return;  // a message of a channel whose record was lost
    writer.write_message(c->second, m.sequence, m.log_time_ns, m.publish_time_ns, m.data);
  });
  writer.close();
  return writer.messages_written();
}

}  // namespace twistmocap::io
