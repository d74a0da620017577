// The message table, derived from the message structs' field visitors, and the payload helpers.
#include "vtolpilot/link/mavlink_messages.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace vtol::mavlink {

// ---- Field types -----------------------------------------------------------------------------

std::size_t field_type_size(FieldType type) {
  switch (type) {
    case FieldType::kU8:
    case FieldType::kI8:
    case FieldType::kChar:
      return 1;
    case FieldType::kU16:
    case FieldType::kI16:
      return 2;
    case FieldType::kU32:
    case FieldType::kI32:
    case FieldType::kF32:
      return 4;
    case FieldType::kU64:
    case FieldType::kI64:
      return 8;
  }
  return 0;
}

const char* to_string(FieldType type) {
  switch (type) {
    case FieldType::kU8:
      return "uint8_t";
    case FieldType::kI8:
      return "int8_t";
    case FieldType::kU16:
      return "uint16_t";
    case FieldType::kI16:
      return "int16_t";
    case FieldType::kU32:
      return "uint32_t";
    case FieldType::kI32:
      return "int32_t";
    case FieldType::kU64:
      return "uint64_t";
    case FieldType::kI64:
      return "int64_t";
    case FieldType::kF32:
      return "float";
    case FieldType::kChar:
      return "char";
  }
  return "?";
}

// ---- The message table -----------------------------------------------------------------------

namespace {

// Lays out a message's fields in the order visited and computes its CRC_EXTRA the way the
// MAVLink generator does: CRC-16 over "NAME ", then for each base field in wire order "type "
// and "name " (and the length byte of an array), the two CRC bytes xor-ed.
class Layout {
 public:
  explicit Layout(const char* message_name) { feed_word(message_name); }
  template <typename T>
  void operator()(const char* name, const T&) {
    add(name, detail::field_type_of<T>(), 1, false);
  }
  template <typename T, std::size_t N>
  void operator()(const char* name, const std::array<T, N>&) {
    add(name, detail::field_type_of<T>(), N, true);
  }
  void operator()(const char* name, const std::string&, std::size_t length) {
    add(name, FieldType::kChar, length, true);
  }
  void extensions() { extension_ = true; }

  // Why the fields cannot be the declared message, or empty when they can.
  std::string problem(std::uint8_t declared_crc_extra) const {
    if (offset_ > 255) return "payload longer than 255 bytes";
    if (!wire_order_) return "base fields not in wire order (largest type first)";
    const auto crc_extra = static_cast<std::uint8_t>((crc_ & 0xFF) ^ (crc_ >> 8));
    if (crc_extra != declared_crc_extra) {
      return "its fields give CRC_EXTRA " + std::to_string(crc_extra) + ", declared " +
             std::to_string(declared_crc_extra) + " (a field's name, type or order differs)";
    }
    return {};
  }
  MessageInfo info(std::uint32_t id, const char* name, std::uint8_t crc_extra) {
    return MessageInfo{id,
                       name,
                       crc_extra,
                       static_cast<std::uint8_t>(offset_),
                       static_cast<std::uint8_t>(base_len_),
                       std::move(fields_)};
  }

 private:
  void add(const char* name, FieldType type, std::size_t count, bool array) {
    const std::size_t size = field_type_size(type);
    fields_.push_back(FieldInfo{name, type, static_cast<std::uint8_t>(offset_),
                                static_cast<std::uint8_t>(count), extension_});
    offset_ += size * count;
    if (extension_) return;  // extensions are neither sorted nor part of CRC_EXTRA
    if (size > last_base_size_) wire_order_ = false;
    last_base_size_ = size;
    base_len_ = offset_;
    feed_word(to_string(type));
    feed_word(name);
    if (array) crc_ = crc_accumulate(static_cast<std::uint8_t>(count), crc_);
  }
  void feed_word(const char* word) {
    crc_ = crc_accumulate(reinterpret_cast<const std::uint8_t*>(word), std::strlen(word), crc_);
    crc_ = crc_accumulate(static_cast<std::uint8_t>(' '), crc_);
  }

  std::vector<FieldInfo> fields_;
  std::size_t offset_ = 0;
  std::size_t base_len_ = 0;
  std::size_t last_base_size_ = 8;
  bool extension_ = false;
  bool wire_order_ = true;
  std::uint16_t crc_ = kCrcInit;
};

template <typename M>
MessageInfo describe() {
  const M m{};
  Layout layout(M::kName);
  M::visit_fields(m, layout);
  const std::string problem = layout.problem(M::kCrcExtra);
  if (!problem.empty()) {
    // A definition error in mavlink_messages.hpp, not a runtime condition: any test run stops.
    std::fprintf(stderr, "vtolpilot: MAVLink message %s is defined wrongly: %s\n", M::kName,
                 problem.c_str());
    std::abort();
  }
  return layout.info(M::kId, M::kName, M::kCrcExtra);
}

template <typename... Messages>
std::vector<MessageInfo> describe_all(MessageList<Messages...>) {
  std::vector<MessageInfo> table;
  table.reserve(sizeof...(Messages));
  (table.push_back(describe<Messages>()), ...);
  return table;
}

}  // namespace

const std::vector<MessageInfo>& known_messages() {
  static const std::vector<MessageInfo> kTable = describe_all(KnownMessages{});
  return kTable;
}

const MessageInfo* find_message(std::uint32_t message_id) {
  for (const MessageInfo& info : known_messages()) {
    if (info.id == message_id) return &info;
  }
  return nullptr;
}

// ---- Field helpers ---------------------------------------------------------------------------

void PayloadWriter::u8(std::size_t offset, std::uint8_t v) {
  if (offset < bytes_.size()) bytes_[offset] = v;
}
void PayloadWriter::u16(std::size_t offset, std::uint16_t v) {
  for (std::size_t i = 0; i < 2; ++i) u8(offset + i, static_cast<std::uint8_t>(v >> (8 * i)));
}
void PayloadWriter::u32(std::size_t offset, std::uint32_t v) {
  for (std::size_t i = 0; i < 4; ++i) u8(offset + i, static_cast<std::uint8_t>(v >> (8 * i)));
}
void PayloadWriter::u64(std::size_t offset, std::uint64_t v) {
  for (std::size_t i = 0; i < 8; ++i) u8(offset + i, static_cast<std::uint8_t>(v >> (8 * i)));
}
void PayloadWriter::f32(std::size_t offset, float v) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  u32(offset, bits);
}

std::uint8_t PayloadReader::u8(std::size_t offset) const {
  return offset < bytes_.size() ? bytes_[offset] : 0;
}
std::uint16_t PayloadReader::u16(std::size_t offset) const {
  return static_cast<std::uint16_t>(u8(offset) | (static_cast<std::uint16_t>(u8(offset + 1)) << 8));
}
std::uint32_t PayloadReader::u32(std::size_t offset) const {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(u8(offset + i)) << (8 * i);
  return v;
}
std::uint64_t PayloadReader::u64(std::size_t offset) const {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(u8(offset + i)) << (8 * i);
  return v;
}
float PayloadReader::f32(std::size_t offset) const {
  const std::uint32_t bits = u32(offset);
  float v = 0.0f;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

}  // namespace vtol::mavlink
