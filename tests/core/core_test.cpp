// Core utilities: CSV reading, the JSON line writer, durations and Expected.
#include <gtest/gtest.h>

#include <cmath>

#include "support/test_support.hpp"
#include "vtolpilot/core/csv.hpp"
#include "vtolpilot/core/expected.hpp"
#include "vtolpilot/core/json.hpp"
#include "vtolpilot/core/time.hpp"

namespace vtol {
namespace {

TEST(Csv, ReadsHeaderThenRowsSkippingBlankLines) {
  // GIVEN a CSV with CRLF line ends and a blank line
  const std::string text = "a,b\r\n1,2\r\n\r\n3,4,5\n";
  csv::LineReader reader(text, "t.csv");
  ASSERT_TRUE(reader.read_header("a,b"));
  // WHEN rows are read THEN the blank line is skipped and line ends removed
  EXPECT_EQ(reader.next_row(), std::optional<std::string_view>("1,2"));
  EXPECT_EQ(reader.next_row(), std::optional<std::string_view>("3,4,5"));
  EXPECT_EQ(reader.next_row(), std::nullopt);
  // AND errors name the file and the last line read
  EXPECT_EQ(reader.error("bad").message, "t.csv:4: bad");
}

TEST(Csv, WrongHeaderIsAnError) {
  csv::LineReader reader("x,y\n", "t.csv");
  Status s = reader.read_header("a,b");
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("t.csv:1: "), std::string::npos) << s.error().message;
  csv::LineReader empty("", "e.csv");
  EXPECT_FALSE(empty.read_header("a,b"));
}

TEST(Csv, SplitKeepsCommasInTheLastField) {
  const auto fields = csv::split("1,2,a,b.png", 3);
  ASSERT_EQ(fields.size(), 3u);
  EXPECT_EQ(fields[2], "a,b.png");
  EXPECT_EQ(csv::split("").size(), 1u);
  EXPECT_EQ(csv::split("1,,3").at(1), "");
}

TEST(Csv, ParseIntIsStrict) {
  int v = 0;
  EXPECT_TRUE(csv::parse_int("-12", v));
  EXPECT_EQ(v, -12);
  unsigned u = 0;
  EXPECT_FALSE(csv::parse_int("-1", u));
  EXPECT_FALSE(csv::parse_int("12 ", v));
  EXPECT_FALSE(csv::parse_int("+3", v));
  EXPECT_FALSE(csv::parse_int("", v));
  std::uint8_t small = 0;
  EXPECT_FALSE(csv::parse_int("256", small));
}

TEST(Csv, ParseDoubleTakesAWholeFiniteNumber) {
  double v = 0;
  EXPECT_TRUE(csv::parse_double("-1.5e2", v));
  EXPECT_DOUBLE_EQ(v, -150.0);
  EXPECT_FALSE(csv::parse_double("", v));
  EXPECT_FALSE(csv::parse_double("3x", v));
  EXPECT_FALSE(csv::parse_double("1.0 ", v));
  EXPECT_FALSE(csv::parse_double("inf", v));
  EXPECT_FALSE(csv::parse_double("nan", v));
}

TEST(Csv, ReadFileNamesAMissingFile) {
  Expected<std::string> r = csv::read_file("/nonexistent/x.csv");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::kNotFound);
  test::TempDir dir;
  test::write_file(dir.file("a.csv"), "h\n");
  EXPECT_EQ(*csv::read_file(dir.file("a.csv")), "h\n");
}

TEST(Json, WritesOneLineObjects) {
  const std::string s = JsonObject()
                            .field("n", 3)
                            .field("x", 0.1)
                            .field("ok", true)
                            .field("name", "a\"b\\c\n")
                            .field("nan", std::nan(""))
                            .field("list", std::vector<double>{1.5, 2})
                            .null_field("none")
                            .field("inner", JsonObject().field("k", std::string("v")))
                            .str();
  EXPECT_EQ(
      s,
      "{\"n\":3,\"x\":0.1,\"ok\":true,\"name\":\"a\\\"b\\\\c\\n\",\"nan\":null,\"list\":[1.5,2],"
      "\"none\":null,\"inner\":{\"k\":\"v\"}}");
}

TEST(Json, NumbersRoundTrip) {
  // Shortest round-trip form: equal doubles print equal bytes, different ones differ.
  EXPECT_EQ(json_number(4.3100000000000005), "4.3100000000000005");
  EXPECT_EQ(json_number(4.31), "4.31");
  EXPECT_EQ(json_number(-0.5), "-0.5");
}

TEST(Time, SecondsConversionsRound) {
  EXPECT_EQ(s_to_us(1.5), 1'500'000);
  EXPECT_EQ(s_to_us(-0.0000015), -2);
  EXPECT_DOUBLE_EQ(us_to_s(250'000), 0.25);
  SimClock clock(10);
  clock.advance_us(5);
  EXPECT_EQ(clock.now_us(), 15);
  MonotonicClock mono;
  EXPECT_GT(mono.now_us(), 0);
}

TEST(Expected, HoldsValueOrError) {
  Expected<int> good = 4;
  ASSERT_TRUE(good);
  EXPECT_EQ(*good, 4);
  Expected<int> bad = make_error(ErrorCode::kTimeout, "slow");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kTimeout);
  EXPECT_STREQ(to_string(ErrorCode::kEndOfStream), "end of stream");
  Status fine = ok_status();
  EXPECT_TRUE(fine);
}

}  // namespace
}  // namespace vtol

namespace vtol {
namespace {

TEST(JsonReader, ReadsBackWhatTheWriterWrites) {
  // GIVEN an object from the writer with nesting, arrays, escapes and a null
  JsonObject inner;
  inner.field("ne", std::vector<double>{1.25, -1e-7}).null_field("none");
  JsonObject o;
  o.field("t_us", static_cast<std::int64_t>(10033333)).field("text", "a \"quoted\"\n\tline");
  o.field("ok", true).field("inner", inner).field("list", std::vector<JsonObject>{inner});
  // WHEN parsed
  const Expected<JsonValue> v = parse_json(o.str());
  // THEN every value is there with its type
  ASSERT_TRUE(v) << v.error().message;
  EXPECT_EQ(v->get("t_us")->as_number(), 10033333.0);
  EXPECT_EQ(v->get("text")->as_string(), "a \"quoted\"\n\tline");
  EXPECT_EQ(v->get("ok")->as_bool(), true);
  EXPECT_EQ(v->path({"inner", "ne"})->as_numbers(2), (std::vector<double>{1.25, -1e-7}));
  EXPECT_TRUE(v->path({"inner", "none"})->is_null());
  EXPECT_EQ(v->get("list")->items().size(), 1u);
  EXPECT_EQ(v->path({"inner", "missing"}), nullptr);
}

TEST(JsonReader, DecodesUnicodeEscapesAndRejectsBadTextWithItsPlace) {
  // GIVEN \u escapes (one a surrogate pair) WHEN parsed THEN UTF-8
  const Expected<JsonValue> v = parse_json(R"(["\u00e9\ud83d\ude00"])");
  ASSERT_TRUE(v);
  EXPECT_EQ(v->items()[0].as_string(), "\xC3\xA9\xF0\x9F\x98\x80");
  // AND broken texts fail with the byte where
  for (const char* bad : {"{", "[1,]", "{\"a\" 1}", "01x", "\"unterminated", "[1] 2", "nul"}) {
    const Expected<JsonValue> e = parse_json(bad);
    EXPECT_FALSE(e) << bad;
    if (!e) {
      EXPECT_NE(e.error().message.find("at byte"), std::string::npos) << bad;
    }
  }
  // AND nesting is bounded
  EXPECT_FALSE(parse_json(std::string(100, '[') + std::string(100, ']')));
}

}  // namespace
}  // namespace vtol
