#include "vtolpilot/app/cmd_mavlink.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>

#include "vtolpilot/app/cli.hpp"
#include "vtolpilot/link/mavlink.hpp"
#include "vtolpilot/link/tlog.hpp"

namespace vtol {

const char* const kUsageMavlink =
    "usage: vtolpilot mavlink dump FILE.tlog [--json]\n"
    "Decodes a telemetry log (a flight directory's flight.tlog, or one from QGroundControl or\n"
    "MAVProxy): one line per record with its time (microseconds since the Unix epoch, as\n"
    "stamped in the file), sender system/component, sequence number, message name and every\n"
    "field by its common.xml name. Messages outside the codec's table are shown by id, damaged\n"
    "frames by what is wrong with them, signed ones marked \"signed\" (the signature is not\n"
    "checked). A summary goes to stderr.\n"
    "  --json   one JSON object per line: "
    "{\"t_us\",\"sys\",\"comp\",\"seq\",\"v\",\"signed\",\"id\",\"name\",\n"
    "           \"status\",\"fields\"} (status ok, unknown-id, crc-error, rejected-incompat,\n"
    "           bad-length; fields only when ok; a float that is NaN or infinite is null)\n"
    "Exit status: 0 the whole file was read (a cut-off last record is tolerated), 1 the file\n"
    "holds something that is not a tlog record, 2 bad arguments or the file cannot be opened.\n";

namespace {

int usage_error(std::ostream& err, const std::string& message) {
  err << "vtolpilot mavlink: " << message << " (see 'vtolpilot mavlink --help')\n";
  return kExitUsage;
}

// Shortest text that reads back as the same float; JSON has no NaN or infinity.
std::string format_float(float v, bool json) {
  if (std::isnan(v)) return json ? "null" : "nan";
  if (std::isinf(v)) return json ? "null" : (v > 0 ? "inf" : "-inf");
  char text[32];
  const std::to_chars_result r = std::to_chars(text, text + sizeof text, v);
  return std::string(text, r.ptr);
}

std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      q += '\\';
      q += c;
    } else if (u < 0x20 || u >= 0x7F) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", u);
      q += esc;
    } else {
      q += c;
    }
  }
  return q + "\"";
}

std::string format_element(const mavlink::FieldInfo& f, const mavlink::PayloadReader& r,
                           std::size_t offset, bool json) {
  using mavlink::FieldType;
  switch (f.type) {
    case FieldType::kU8:
      return std::to_string(r.u8(offset));
    case FieldType::kI8:
      return std::to_string(r.i8(offset));
    case FieldType::kU16:
      return std::to_string(r.u16(offset));
    case FieldType::kI16:
      return std::to_string(r.i16(offset));
    case FieldType::kU32:
      return std::to_string(r.u32(offset));
    case FieldType::kI32:
      return std::to_string(r.i32(offset));
    case FieldType::kU64:
      return std::to_string(r.u64(offset));
    case FieldType::kI64:
      return std::to_string(r.i64(offset));
    case FieldType::kF32:
      return format_float(r.f32(offset), json);
    case FieldType::kChar:
      break;
  }
  return "?";
}

std::string format_field(const mavlink::FieldInfo& f, const mavlink::PayloadReader& r, bool json) {
  if (f.type == mavlink::FieldType::kChar) {
    std::string text;
    for (std::size_t i = 0; i < f.count; ++i) {
      const std::uint8_t c = r.u8(f.offset + i);
      if (c == 0) break;
      text.push_back(static_cast<char>(c));
    }
    return quoted(text);
  }
  if (f.count == 1) return format_element(f, r, f.offset, json);
  std::string list = "[";
  for (std::size_t i = 0; i < f.count; ++i) {
    if (i > 0) list += ",";
    list += format_element(f, r, f.offset + i * mavlink::field_type_size(f.type), json);
  }
  return list + "]";
}

std::string json_line(const mavlink::TlogEntry& e) {
  const mavlink::Frame& f = e.frame;
  const mavlink::MessageInfo* info = mavlink::find_message(f.message_id);
  std::string line =
      "{\"t_us\":" + std::to_string(e.t_epoch_us) + ",\"sys\":" + std::to_string(f.system_id) +
      ",\"comp\":" + std::to_string(f.component_id) + ",\"seq\":" + std::to_string(f.seq) +
      ",\"v\":" + (f.v2 ? "2" : "1") + ",\"signed\":" + (f.is_signed() ? "true" : "false") +
      ",\"id\":" + std::to_string(f.message_id) +
      ",\"name\":" + (info != nullptr ? quoted(info->name) : "null") +
      ",\"status\":" + quoted(mavlink::to_string(e.result));
  if (e.result == mavlink::DecodeResult::kOk) {
    const mavlink::PayloadReader r(f.payload);
    line += ",\"fields\":{";
    for (std::size_t i = 0; i < info->fields.size(); ++i) {
      if (i > 0) line += ",";
      line += quoted(info->fields[i].name) + ":" + format_field(info->fields[i], r, true);
    }
    line += "}";
  } else {
    line += ",\"bytes\":" + std::to_string(e.bytes.size());
  }
  return line + "}";
}

std::string text_line(const mavlink::TlogEntry& e) {
  const mavlink::Frame& f = e.frame;
  const mavlink::MessageInfo* info = mavlink::find_message(f.message_id);
  char head[96];
  std::snprintf(head, sizeof head, "%lld.%06lld %u/%u seq %u%s ",
                static_cast<long long>(e.t_epoch_us / 1000000),
                static_cast<long long>(e.t_epoch_us % 1000000), f.system_id, f.component_id, f.seq,
                f.v2 ? (f.is_signed() ? " signed" : "") : " v1");
  std::string line = head;
  line += info != nullptr ? info->name : "#" + std::to_string(f.message_id);
  if (e.result != mavlink::DecodeResult::kOk) {
    return line + " (" + mavlink::to_string(e.result) + ", " + std::to_string(e.bytes.size()) +
           " bytes)";
  }
  const mavlink::PayloadReader r(f.payload);
  for (const mavlink::FieldInfo& field : info->fields) {
    line += " ";
    line += field.name;
    line += "=" + format_field(field, r, false);
  }
  return line;
}

}  // namespace

int cmd_mavlink(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.empty()) return usage_error(err, "say what to do: dump FILE.tlog");
  if (args[0] != "dump") return usage_error(err, "unknown action '" + args[0] + "' (dump)");
  if (args.size() < 2 || args[1].rfind("--", 0) == 0) {
    return usage_error(err, "dump needs the FILE.tlog to read");
  }
  const std::string path = args[1];
  Expected<CommandArgs> options =
      CommandArgs::parse(std::vector<std::string>(args.begin() + 2, args.end()), {}, {"json"});
  if (!options) return usage_error(err, options.error().message);
  const bool json = options->has("json");

  Expected<mavlink::TlogReader> reader = mavlink::TlogReader::open(path);
  if (!reader) return usage_error(err, reader.error().message);

  std::uint64_t unknown = 0;
  std::uint64_t unusable = 0;
  std::uint64_t signed_frames = 0;
  while (std::optional<mavlink::TlogEntry> entry = reader->next_entry()) {
    out << (json ? json_line(*entry) : text_line(*entry)) << "\n";
    if (entry->result == mavlink::DecodeResult::kUnknownId) {
      ++unknown;
    } else if (entry->result != mavlink::DecodeResult::kOk) {
      ++unusable;
    } else if (entry->frame.is_signed()) {
      ++signed_frames;
    }
  }
  const mavlink::TlogReaderStats& s = reader->stats();
  err << "vtolpilot mavlink dump: " << path << ": " << s.records + s.skipped << " records, "
      << s.records << " decoded (" << signed_frames << " signed), " << unknown << " unknown id, "
      << unusable << " damaged or rejected" << (s.truncated ? "; the last record is cut off" : "")
      << "\n";
  if (reader->error()) {
    err << "vtolpilot mavlink dump: " << reader->error()->message << "\n";
    return kExitFailed;
  }
  return kExitOk;
}

}  // namespace vtol
