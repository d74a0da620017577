// .tlog writer and reader: byte format, round trip, truncated and damaged files.
#include "vtolpilot/link/tlog.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace vtol::mavlink {
namespace {

using Bytes = std::vector<std::uint8_t>;

std::vector<Bytes> sample_frames() {
  Encoder fc(1, 1);
  Encoder us(1, kMavCompIdOnboardComputer);
  Heartbeat hb;
  hb.type = kMavTypeQuadrotor;
  hb.autopilot = kMavAutopilotArdupilotmega;
  return {fc.encode(kMsgIdHeartbeat, pack(hb)),
          us.encode(kMsgIdStatustext, pack(Statustext{kMavSeverityNotice, "engaged"})),
          fc.encode(kMsgIdAttitude, pack(Attitude{10, 0.1f, 0.2f, 0.3f, 0, 0, 0}))};
}

Bytes file_bytes(const std::string& path) {
  const std::string s = test::read_file(path);
  return Bytes(s.begin(), s.end());
}

void write_bytes(const std::string& path, const Bytes& bytes) {
  test::write_file(path, std::string(bytes.begin(), bytes.end()));
}

std::vector<TlogRecord> read_all(TlogReader& reader) {
  std::vector<TlogRecord> records;
  while (auto r = reader.next()) records.push_back(std::move(*r));
  return records;
}

TEST(Tlog, RecordIsBigEndianMicrosecondsThenTheFrame) {
  // GIVEN one frame written at 2024-05-01T00:00:00.123456Z
  test::TempDir dir;
  const std::string path = dir.file("flight.tlog");
  const TimeUs t_us = 1714521600123456;
  const Bytes frame = sample_frames()[0];
  {
    Expected<TlogWriter> writer = TlogWriter::open(path);
    ASSERT_TRUE(writer) << writer.error().message;
    ASSERT_TRUE(writer->write(t_us, frame));
    ASSERT_TRUE(writer->flush());
  }
  // THEN the file is the 8-byte big-endian timestamp followed by the frame, nothing else
  Bytes expected = {0x00, 0x06, 0x17, 0x59, 0x2A, 0xEF, 0x62, 0x40};  // 1714521600123456
  expected.insert(expected.end(), frame.begin(), frame.end());
  EXPECT_EQ(file_bytes(path), expected);
}

TEST(Tlog, WriteThenReadRoundTrips) {
  // GIVEN three frames written with increasing timestamps
  test::TempDir dir;
  const std::string path = dir.file("flight.tlog");
  const std::vector<Bytes> frames = sample_frames();
  {
    Expected<TlogWriter> writer = TlogWriter::open(path);
    ASSERT_TRUE(writer);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      ASSERT_TRUE(
          writer->write(1'700'000'000'000'000 + static_cast<TimeUs>(i) * 20'000, frames[i]));
    }
    EXPECT_EQ(writer->records_written(), 3u);
    ASSERT_TRUE(writer->close());
    EXPECT_FALSE(writer->write(0, frames[0]));  // closed
  }
  // WHEN read back
  Expected<TlogReader> reader = TlogReader::open(path);
  ASSERT_TRUE(reader) << reader.error().message;
  const std::vector<TlogRecord> records = read_all(*reader);
  // THEN timestamps and frames are exactly what was written
  ASSERT_EQ(records.size(), 3u);
  for (std::size_t i = 0; i < records.size(); ++i) {
    EXPECT_EQ(records[i].t_epoch_us, 1'700'000'000'000'000 + static_cast<TimeUs>(i) * 20'000);
    EXPECT_EQ(records[i].frame.raw, frames[i]);
  }
  EXPECT_EQ(records[1].frame.component_id, kMavCompIdOnboardComputer);
  EXPECT_EQ(unpack_statustext(records[1].frame)->text, "engaged");
  EXPECT_FALSE(reader->stats().truncated);
  EXPECT_FALSE(reader->error().has_value());
  EXPECT_FALSE(reader->next().has_value());  // stays at the end
}

TEST(Tlog, FlushHandsTheBytesToTheOs) {
  // GIVEN a writer still open
  test::TempDir dir;
  const std::string path = dir.file("live.tlog");
  Expected<TlogWriter> writer = TlogWriter::open(path);
  ASSERT_TRUE(writer);
  const Bytes frame = sample_frames()[0];
  ASSERT_TRUE(writer->write(42, frame));
  // WHEN flushed
  ASSERT_TRUE(writer->flush());
  // THEN another reader of the file already sees the record
  EXPECT_EQ(file_bytes(path).size(), 8 + frame.size());
  Expected<TlogReader> reader = TlogReader::open(path);
  ASSERT_TRUE(reader);
  auto record = reader->next();
  ASSERT_TRUE(record.has_value());
  EXPECT_EQ(record->t_epoch_us, 42);
}

TEST(Tlog, WriterIsMovable) {
  test::TempDir dir;
  Expected<TlogWriter> opened = TlogWriter::open(dir.file("m.tlog"));
  ASSERT_TRUE(opened);
  TlogWriter moved = std::move(opened).value();
  EXPECT_TRUE(moved.write(1, sample_frames()[0]));
  EXPECT_TRUE(moved.flush());
  EXPECT_EQ(file_bytes(dir.file("m.tlog")).size(), 8 + sample_frames()[0].size());
}

TEST(Tlog, TruncatedLastRecordIsTolerated) {
  // GIVEN a file of three records cut at every length inside the last record (a killed writer)
  test::TempDir dir;
  const std::string full_path = dir.file("full.tlog");
  const std::vector<Bytes> frames = sample_frames();
  {
    Expected<TlogWriter> writer = TlogWriter::open(full_path);
    ASSERT_TRUE(writer);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      ASSERT_TRUE(writer->write(static_cast<TimeUs>(i + 1), frames[i]));
    }
  }
  const Bytes full = file_bytes(full_path);
  const std::size_t last_start = full.size() - 8 - frames[2].size();
  for (std::size_t cut = last_start; cut < full.size(); ++cut) {
    const std::string path = dir.file("cut.tlog");
    write_bytes(path, Bytes(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(cut)));
    // WHEN it is read
    Expected<TlogReader> reader = TlogReader::open(path);
    ASSERT_TRUE(reader);
    const std::vector<TlogRecord> records = read_all(*reader);
    // THEN the complete records come back, and the cut is reported only if inside a record
    SCOPED_TRACE("cut at " + std::to_string(cut));
    ASSERT_EQ(records.size(), 2u);
    EXPECT_EQ(records[1].frame.raw, frames[1]);
    EXPECT_EQ(reader->stats().truncated, cut != last_start);
    EXPECT_FALSE(reader->error().has_value());
  }
}

TEST(Tlog, SkipsUnusableRecordsAndStopsAtNonRecords) {
  // GIVEN a record with an unknown id, a good one, then bytes that are no record at all
  test::TempDir dir;
  const std::string path = dir.file("odd.tlog");
  const Bytes unknown = {0xFD, 0x02, 0x00, 0x00, 0x00, 0x01, 0x01,
                         24,   0x00, 0x00, 0xAA, 0xBB, 0x12, 0x34};
  const Bytes good = sample_frames()[0];
  {
    Expected<TlogWriter> writer = TlogWriter::open(path);
    ASSERT_TRUE(writer);
    ASSERT_TRUE(writer->write(1, unknown));
    ASSERT_TRUE(writer->write(2, good));
    ASSERT_TRUE(writer->write(3, Bytes{0x00, 0x11, 0x22}));  // not a MAVLink frame
    ASSERT_TRUE(writer->write(4, good));
  }
  // WHEN read
  Expected<TlogReader> reader = TlogReader::open(path);
  ASSERT_TRUE(reader);
  const std::vector<TlogRecord> records = read_all(*reader);
  // THEN the unknown record is skipped, the good one returned, and the damage reported
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].t_epoch_us, 2);
  EXPECT_EQ(reader->stats().skipped, 1u);
  ASSERT_TRUE(reader->error().has_value());
  EXPECT_EQ(reader->error()->code, ErrorCode::kProtocol);
  EXPECT_NE(reader->error()->message.find("odd.tlog"), std::string::npos);
}

TEST(Tlog, OpenErrorsNameTheFile) {
  test::TempDir dir;
  Expected<TlogReader> reader = TlogReader::open(dir.file("missing.tlog"));
  ASSERT_FALSE(reader);
  EXPECT_EQ(reader.error().code, ErrorCode::kNotFound);
  EXPECT_NE(reader.error().message.find("missing.tlog"), std::string::npos);
  EXPECT_NE(reader.error().message.find("No such file"), std::string::npos);
  Expected<TlogWriter> writer = TlogWriter::open(dir.file("no/such/dir/x.tlog"));
  ASSERT_FALSE(writer);
  EXPECT_NE(writer.error().message.find("x.tlog"), std::string::npos);
}

TEST(Tlog, EmptyFileHasNoRecords) {
  test::TempDir dir;
  write_bytes(dir.file("empty.tlog"), {});
  Expected<TlogReader> reader = TlogReader::open(dir.file("empty.tlog"));
  ASSERT_TRUE(reader);
  EXPECT_FALSE(reader->next().has_value());
  EXPECT_FALSE(reader->stats().truncated);
}

}  // namespace
}  // namespace vtol::mavlink
