// libFuzzer target for the tlog reader (mavlink::TlogReader, used by replay, `mavlink dump` and
// the evaluation): any bytes as a .tlog file, read through an in-memory file (the reader takes a
// path). Properties, for any input:
// - the records read, re-written by TlogWriter, are exactly the bytes the reader went over (the
//   reader frames by each MAVLink header's claimed length and loses nothing it accepted);
// - it went over the whole file, unless it stopped at a truncated last record or at data that
//   is no record, and then it says which (truncated, or an error with a message);
// - each record's frame is as long as its header claims, and a usable one (kOk) re-decodes to
//   itself from the record's bytes;
// - the counters add up, and next() returns exactly the usable records of next_entry().
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "fuzz/fuzz_support.hpp"
#include "vtolpilot/link/tlog.hpp"

namespace vtol::mavlink {
namespace {

void check(const std::uint8_t* data, std::size_t size) {
  const fuzz::MemFile file(data, size);
  Expected<TlogReader> reader = TlogReader::open(file.path());
  fuzz::require(reader.has_value(), "the reader opens a readable file");
  std::vector<TlogEntry> entries;
  while (std::optional<TlogEntry> e = reader->next_entry()) entries.push_back(std::move(*e));
  const TlogReaderStats stats = reader->stats();

  std::size_t consumed = 0;
  std::uint64_t usable = 0;
  for (const TlogEntry& e : entries) {
    consumed += 8 + e.bytes.size();
    const std::optional<std::size_t> claimed = claimed_frame_length(e.bytes.data(), e.bytes.size());
    fuzz::require(claimed && *claimed == e.bytes.size(), "a record is its claimed length");
    if (e.result != DecodeResult::kOk) continue;
    ++usable;
    Frame again;
    std::size_t used = 0;
    fuzz::require(decode_frame(e.bytes.data(), e.bytes.size(), again, used) == DecodeResult::kOk &&
                      used == e.bytes.size() && again.raw == e.frame.raw &&
                      again.payload == e.frame.payload && e.frame.raw == e.bytes,
                  "a usable record re-decodes to its frame");
  }
  fuzz::require(stats.records == usable && stats.records + stats.skipped == entries.size(),
                "records + skipped = entries read");
  fuzz::require(consumed <= size, "the records fit in the file");
  if (reader->error()) {
    fuzz::require(!reader->error()->message.empty(), "an error has a message");
    fuzz::require(consumed < size, "an error leaves bytes unread");
  } else if (stats.truncated) {
    fuzz::require(consumed < size, "a truncated record leaves bytes unread");
  } else {
    fuzz::require(consumed == size, "a clean end reads the whole file");
  }

  // The writer gives back the bytes read.
  const fuzz::MemFile out(nullptr, 0);
  {
    Expected<TlogWriter> writer = TlogWriter::open(out.path());
    fuzz::require(writer.has_value(), "the writer opens an in-memory file");
    for (const TlogEntry& e : entries) {
      fuzz::require(writer->write(e.t_epoch_us, e.bytes).has_value(), "the writer writes");
    }
    fuzz::require(writer->close().has_value(), "the writer closes");
  }
  fuzz::require(out.contents() == fuzz::text_of(data, consumed),
                "re-writing the records gives the bytes read");

  // next() skips exactly what next_entry() marks unusable.
  Expected<TlogReader> again = TlogReader::open(file.path());
  fuzz::require(again.has_value(), "the reader opens the file again");
  std::size_t k = 0;
  while (std::optional<TlogRecord> r = again->next()) {
    while (k < entries.size() && entries[k].result != DecodeResult::kOk) ++k;
    fuzz::require(k < entries.size() && r->t_epoch_us == entries[k].t_epoch_us &&
                      r->frame.raw == entries[k].bytes,
                  "next() gives the usable entries in order");
    ++k;
  }
  fuzz::require(again->stats().records == stats.records, "next() counts the same records");
}

}  // namespace
}  // namespace vtol::mavlink

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  vtol::mavlink::check(data, size);
  return 0;
}
