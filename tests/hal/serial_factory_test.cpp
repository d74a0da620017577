// make_serial_link() and describe(SerialOptions).
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "vtolpilot/config/schema.hpp"
#include "vtolpilot/hal/backends.hpp"
#include "vtolpilot/hal/serial_backends.hpp"

namespace vtol {
namespace {

// Records which attributes describe() declares and with what kind, and can poke values.
class RecordingSchema final : public config::Schema {
 public:
  std::map<std::string, std::string> kinds;
  TimeUs* epoch_offset = nullptr;
  std::vector<std::string> type_choices;

  void number(const char* a, double&, config::Dimension, double, double, const char*) override {
    kinds[a] = "number";
  }
  void integer(const char* a, int&, int, int, const char*) override { kinds[a] = "integer"; }
  void duration(const char* a, TimeUs& v, TimeUs, TimeUs, const char*) override {
    kinds[a] = "duration";
    if (std::string(a) == "epoch_offset") epoch_offset = &v;
  }
  void text(const char* a, std::string&, const char*) override { kinds[a] = "text"; }
  void choice(const char* a, std::string&, const std::vector<std::string>& options,
              const char*) override {
    kinds[a] = "choice";
    if (std::string(a) == "type") type_choices = options;
  }
  void path(const char* a, std::string&, const char*) override { kinds[a] = "path"; }
  void flag(const char* a, bool&, const char*) override { kinds[a] = "flag"; }
  void child(const char*, const char*, const std::function<void(Schema&)>&) override {}
  void list(const char*, const char*, std::size_t, std::size_t,
            const config::ListAccess&) override {}
};

TEST(SerialFactory, DescribeDeclaresEveryOption) {
  // GIVEN default options
  SerialOptions options;
  RecordingSchema schema;
  // WHEN described
  describe(schema, options);
  // THEN each member is an attribute of the right kind
  EXPECT_EQ(schema.kinds["type"], "choice");
  EXPECT_EQ(schema.type_choices,
            (std::vector<std::string>{"serial", "tlog", "pty", "udp", "tcp", "sim"}));
  EXPECT_EQ(schema.kinds["device"], "path");
  EXPECT_EQ(schema.kinds["baud"], "integer");
  EXPECT_EQ(schema.kinds["path"], "path");
  EXPECT_EQ(schema.kinds["replay_system_id"], "integer");
  EXPECT_EQ(schema.kinds["replay_component_id"], "integer");
  EXPECT_EQ(schema.kinds["epoch_offset"], "duration");
  EXPECT_EQ(schema.kinds["timeout"], "duration");
  EXPECT_EQ(schema.kinds["max_consecutive_failures"], "integer");
  EXPECT_EQ(schema.kinds["local_address"], "text");
  EXPECT_EQ(schema.kinds["local_port"], "integer");
  EXPECT_EQ(schema.kinds["remote_address"], "text");
  EXPECT_EQ(schema.kinds["remote_port"], "integer");
  EXPECT_EQ(schema.kinds["mode"], "choice");
  EXPECT_EQ(schema.kinds["address"], "text");
  EXPECT_EQ(schema.kinds["port"], "integer");
  // AND epoch_offset binds tlog_epoch_offset_us, default 0
  ASSERT_EQ(schema.epoch_offset, &options.tlog_epoch_offset_us);
  EXPECT_EQ(options.tlog_epoch_offset_us, 0);
}

TEST(SerialFactory, PicksTheBackendByType) {
  SerialOptions options;
  options.type = "serial";
  options.device = "/dev/ttyS0";
  auto serial = make_serial_link(options);
  ASSERT_TRUE(serial);
  EXPECT_NE(dynamic_cast<LibSerialLink*>(serial->get()), nullptr);
  options.type = "pty";
  auto pty = make_serial_link(options);
  ASSERT_TRUE(pty);
  EXPECT_NE(dynamic_cast<PtySerialLink*>(pty->get()), nullptr);
  options.type = "tlog";
  options.path = "/tmp/x.tlog";
  auto tlog = make_serial_link(options);
  ASSERT_TRUE(tlog);
  EXPECT_NE(dynamic_cast<TlogReplayLink*>(tlog->get()), nullptr);
  // Health settings come from the options.
  options.timeout_us = 1234567;
  options.max_consecutive_failures = 9;
  auto tuned = make_serial_link(options);
  ASSERT_TRUE(tuned);
  EXPECT_EQ((*tuned)->health().options().timeout_us, 1234567);
  EXPECT_EQ((*tuned)->health().options().max_consecutive_failures, 9);
}

TEST(SerialFactory, RejectsBadOptions) {
  SerialOptions options;
  options.type = "usb";
  auto unknown = make_serial_link(options);
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(unknown.error().message.find("usb"), std::string::npos);
  options.type = "tlog";
  options.path.clear();
  EXPECT_FALSE(make_serial_link(options));
  options.type = "serial";
  options.device.clear();
  EXPECT_FALSE(make_serial_link(options));
}

}  // namespace
}  // namespace vtol
