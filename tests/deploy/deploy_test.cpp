// Checks of the deployment files: the systemd unit, the sysusers file and the tools/*.sh scripts.
// They drive the real tools (systemd-analyze, systemd-sysusers, bash, sh) through the shell.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace vtol {
namespace {

using test::CommandResult;
using test::read_file;
using test::run_command;
using test::source_dir;
using test::TempDir;
using test::write_file;

std::string unit_path() {
  return source_dir() + "/systemd/vtolpilot.service";
}
std::string sysusers_path() {
  return source_dir() + "/systemd/vtolpilot.sysusers";
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Single quotes for the shell, so paths with any character survive run_command.
std::string shell_quote(const std::string& word) {
  std::string quoted = "'";
  for (char c : word) quoted += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// Every "Key=value" of a unit file, keys repeated as often as the file repeats them.
std::multimap<std::string, std::string> unit_settings(const std::string& text) {
  std::multimap<std::string, std::string> settings;
  for (const std::string& line : lines_of(text)) {
    if (line.empty() || line[0] == '#' || line[0] == ';' || line[0] == '[') continue;
    const auto eq = line.find('=');
    if (eq != std::string::npos) settings.emplace(line.substr(0, eq), line.substr(eq + 1));
  }
  return settings;
}

bool has_setting(const std::multimap<std::string, std::string>& settings, const std::string& key,
                 const std::string& value) {
  const auto range = settings.equal_range(key);
  for (auto it = range.first; it != range.second; ++it) {
    if (it->second == value) return true;
  }
  return false;
}

// systemd-analyze verify exits 0 even when it ignores an unknown key or a bad value ("Unknown
// key ..., ignoring"), and in a container it may also complain about the environment (no
// running systemd, targets it cannot load). Every complaint about the unit itself names it
// ("<path>:<line>: ..." or "vtolpilot.service: ..."), so those lines are the errors; the rest is
// the environment's and ignored.
std::vector<std::string> unit_errors(const CommandResult& verify, const std::string& unit_name) {
  std::vector<std::string> errors;
  for (const std::string& line : lines_of(verify.output)) {
    if (contains(line, unit_name)) errors.push_back(line);
  }
  if (verify.exit_code != 0 && errors.empty()) {
    errors.push_back("systemd-analyze exit " + std::to_string(verify.exit_code) + ": " +
                     verify.output);
  }
  return errors;
}

// The shipped unit with ExecStart pointed at the built binary, which verify requires to exist.
std::string unit_for_verify() {
  std::string unit = read_file(unit_path());
  const std::string installed = "ExecStart=/usr/local/bin/vtolpilot ";
  const auto at = unit.find(installed);
  if (at == std::string::npos) return "";
  unit.replace(at, installed.size(), "ExecStart=" + test::binary_path() + " ");
  return unit;
}

CommandResult verify_unit(const TempDir& dir, const std::string& unit_text) {
  write_file(dir.file("vtolpilot.service"), unit_text);
  return run_command("systemd-analyze verify " + shell_quote(dir.file("vtolpilot.service")));
}

TEST(SystemdUnit, PassesSystemdAnalyzeVerify) {
  // GIVEN the shipped unit, its ExecStart pointed at the binary built here
  TempDir dir;
  const std::string unit = unit_for_verify();
  ASSERT_FALSE(unit.empty()) << "no 'ExecStart=/usr/local/bin/vtolpilot ' line in the unit";
  // WHEN systemd verifies it
  const CommandResult verify = verify_unit(dir, unit);
  // THEN it finds nothing wrong with the unit
  EXPECT_TRUE(unit_errors(verify, "vtolpilot.service").empty()) << verify.output;
}

TEST(SystemdUnit, VerifyCheckCatchesIgnoredSettings) {
  // GIVEN the unit with a misspelt key and a bad value added (systemd only warns about these)
  TempDir dir;
  const std::string unit =
      unit_for_verify() + "\n[Service]\nProtectSytem=strict\nDeviceAllow=/dev/video0 rx\n";
  // WHEN systemd verifies it
  const CommandResult verify = verify_unit(dir, unit);
  // THEN the check used above reports both, so it is not vacuous
  const std::vector<std::string> errors = unit_errors(verify, "vtolpilot.service");
  EXPECT_EQ(errors.size(), 2u) << verify.output;
}

TEST(SystemdUnit, VerifyCheckCatchesMissingExecutable) {
  // GIVEN the unit with ExecStart naming a binary that does not exist
  TempDir dir;
  std::string unit = read_file(unit_path());
  const std::string installed = "ExecStart=/usr/local/bin/vtolpilot ";
  ASSERT_NE(unit.find(installed), std::string::npos);
  unit.replace(unit.find(installed), installed.size(),
               "ExecStart=" + dir.file("no-such-vtolpilot") + " ");
  // WHEN systemd verifies it
  const CommandResult verify = verify_unit(dir, unit);
  // THEN that is an error of the unit
  EXPECT_FALSE(unit_errors(verify, "vtolpilot.service").empty()) << verify.output;
}

TEST(SystemdUnit, IsANotifyServiceWithWatchdogAndRestart) {
  // GIVEN the shipped unit
  const auto settings = unit_settings(read_file(unit_path()));
  // WHEN its service settings are read
  // THEN systemd waits for READY=1, expects pets every 2 s and restarts it after a failure
  EXPECT_TRUE(has_setting(settings, "Type", "notify"));
  EXPECT_TRUE(has_setting(settings, "NotifyAccess", "main"));
  EXPECT_TRUE(has_setting(settings, "WatchdogSec", "2s"));
  EXPECT_TRUE(has_setting(settings, "Restart", "on-failure"));
  EXPECT_EQ(settings.count("RestartSec"), 1u);
  EXPECT_TRUE(has_setting(settings, "ExecStart",
                          "/usr/local/bin/vtolpilot run --config /etc/vtolpilot/vtolpilot.xml"));
  EXPECT_TRUE(has_setting(settings, "User", "vtolpilot"));
  EXPECT_TRUE(has_setting(settings, "WantedBy", "multi-user.target"));
}

TEST(SystemdUnit, HasTheHardeningSettings) {
  // GIVEN the shipped unit
  const auto settings = unit_settings(read_file(unit_path()));
  // WHEN its sandbox settings are read
  // THEN the filesystem is read-only but for the log directory, devices are closed but for the
  // camera, the I2C buses and the UART, and the kernel and other processes are out of reach
  const std::vector<std::pair<std::string, std::string>> required = {
      {"NoNewPrivileges", "yes"},
      {"ProtectSystem", "strict"},
      {"ProtectHome", "yes"},
      {"PrivateTmp", "yes"},
      {"ReadWritePaths", "/var/log/vtolpilot"},
      {"LogsDirectory", "vtolpilot"},
      {"DevicePolicy", "closed"},
      {"DeviceAllow", "/dev/video0 rw"},
      {"DeviceAllow", "char-i2c rw"},
      {"DeviceAllow", "/dev/ttyO2 rw"},
      {"DeviceAllow", "char-ttyS rw"},
      {"ProtectKernelModules", "yes"},
      {"ProtectControlGroups", "yes"},
      {"RestrictNamespaces", "yes"},
      {"RestrictSUIDSGID", "yes"},
      {"LockPersonality", "yes"},
      {"MemoryDenyWriteExecute", "yes"},
      {"CapabilityBoundingSet", ""},
      {"SystemCallArchitectures", "native"},
  };
  for (const auto& [key, value] : required) {
    EXPECT_TRUE(has_setting(settings, key, value)) << key << "=" << value;
  }
  // PrivateDevices= would hide /dev/video0, /dev/i2c-* and the tty behind a private /dev.
  EXPECT_FALSE(has_setting(settings, "PrivateDevices", "yes"));
  // One writable path only.
  EXPECT_EQ(settings.count("ReadWritePaths"), 1u);
}

// Runs systemd-sysusers on the shipped file against a copy of this machine's passwd and group
// files in `root`, with `group_lines` replacing the group file.
CommandResult sysusers_in(const TempDir& root, const std::string& group_lines) {
  write_file(root.file("etc/passwd"), read_file("/etc/passwd"));
  write_file(root.file("etc/group"), group_lines);
  return run_command("systemd-sysusers --root=" + shell_quote(root.path()) + " " +
                     shell_quote(sysusers_path()));
}

// The member list of `group` in a group file, empty when the group is absent.
std::set<std::string> members_of(const std::string& group_file, const std::string& group) {
  for (const std::string& line : lines_of(group_file)) {
    if (line.rfind(group + ":", 0) != 0) continue;
    std::set<std::string> members;
    std::istringstream list(line.substr(line.rfind(':') + 1));
    for (std::string member; std::getline(list, member, ',');) members.insert(member);
    return members;
  }
  return {};
}

TEST(Sysusers, CreatesTheUserAndTheMissingI2cGroup) {
  // GIVEN a system without an i2c group (a Debian image without i2c-tools)
  TempDir root;
  const std::string groups = "root:x:0:\ndialout:x:20:\nvideo:x:44:\n";
  // WHEN systemd-sysusers applies the shipped file
  const CommandResult result = sysusers_in(root, groups);
  // THEN the vtolpilot user exists, with no login shell, in video, dialout and a new i2c group
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const std::string passwd = read_file(root.file("etc/passwd"));
  const std::string group = read_file(root.file("etc/group"));
  EXPECT_TRUE(contains(passwd, "\nvtolpilot:x:") || passwd.rfind("vtolpilot:x:", 0) == 0);
  EXPECT_TRUE(contains(passwd, ":/usr/sbin/nologin")) << passwd;
  EXPECT_EQ(members_of(group, "video").count("vtolpilot"), 1u) << group;
  EXPECT_EQ(members_of(group, "dialout").count("vtolpilot"), 1u) << group;
  EXPECT_EQ(members_of(group, "i2c").count("vtolpilot"), 1u) << group;
}

TEST(Sysusers, KeepsAnExistingI2cGroup) {
  // GIVEN a board image whose i2c group already exists (and owns /dev/i2c-* through udev)
  TempDir root;
  const std::string groups = "root:x:0:\ndialout:x:20:\nvideo:x:44:\ni2c:x:998:pi\n";
  // WHEN systemd-sysusers applies the shipped file
  const CommandResult result = sysusers_in(root, groups);
  // THEN vtolpilot joins that group, whose id and members stay
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const std::string group = read_file(root.file("etc/group"));
  EXPECT_TRUE(contains(group, "i2c:x:998:")) << group;
  EXPECT_EQ(members_of(group, "i2c"), (std::set<std::string>{"pi", "vtolpilot"})) << group;
}

TEST(ShellScripts, AllParse) {
  // GIVEN every script in tools/
  std::vector<std::string> scripts;
  for (const auto& entry : std::filesystem::directory_iterator(source_dir() + "/tools")) {
    if (entry.path().extension() == ".sh") scripts.push_back(entry.path().string());
  }
  ASSERT_GE(scripts.size(), 3u) << "install-deps.sh, cross-build.sh, deploy.sh at least";
  for (const std::string& script : scripts) {
    // WHEN bash parses it without running it
    const CommandResult result = run_command("bash -n " + shell_quote(script));
    // THEN it has no syntax error
    EXPECT_EQ(result.exit_code, 0) << script << ":\n" << result.output;
  }
}

TEST(CrossBuild, RefusesAnUnknownArchitectureAndTheHostRoot) {
  // GIVEN cross-build.sh
  const std::string script = shell_quote(source_dir() + "/tools/cross-build.sh");
  // WHEN it is asked for an unknown architecture, or to make "/" its target tree
  const CommandResult unknown = run_command(script + " mips --setup-only");
  const CommandResult host_root = run_command("VTOL_SYSROOT=/ " + script + " armhf --setup-only");
  // THEN both stop with a usage error before touching anything (the tree is rm -rf'd when
  // rebuilt, so "/" must never get that far)
  EXPECT_EQ(unknown.exit_code, 2) << unknown.output;
  EXPECT_TRUE(contains(unknown.output, "unknown architecture 'mips'")) << unknown.output;
  EXPECT_EQ(host_root.exit_code, 2) << host_root.output;
  EXPECT_TRUE(contains(host_root.output, "VTOL_SYSROOT=/")) << host_root.output;
}

TEST(Toolchains, StopWithAHintWhenTheTargetTreeIsMissing) {
  for (const std::string arch : {"armhf", "aarch64"}) {
    // GIVEN a project configured with the toolchain file and a target tree that does not exist
    TempDir dir;
    write_file(dir.file("src/CMakeLists.txt"),
               "cmake_minimum_required(VERSION 3.25)\nproject(probe CXX)\n");
    // WHEN cmake reads the toolchain file (before it looks for the cross compiler)
    const CommandResult result = run_command(
        "cmake -S " + shell_quote(dir.file("src")) + " -B " + shell_quote(dir.file("build")) +
        " -DCMAKE_TOOLCHAIN_FILE=" + shell_quote(source_dir() + "/toolchains/" + arch + ".cmake") +
        " -DVTOL_SYSROOT=" + shell_quote(dir.file("no-tree")));
    // THEN it stops and says how to make the tree
    EXPECT_NE(result.exit_code, 0) << arch << ": " << result.output;
    EXPECT_TRUE(contains(result.output, "tools/cross-build.sh")) << arch << ": " << result.output;
  }
}

// A directory of stand-ins put first on PATH: ssh and scp log their words to `log` (ssh parses
// its remote command with /bin/sh, as the board's login shell would, and logs the words it gets).
struct FakeRemote {
  TempDir dir;
  std::string bin = dir.file("bin");
  std::string log = dir.file("calls.log");

  FakeRemote() {
    write_file(
        bin + "/ssh",
        "#!/bin/sh\n"
        "for last; do :; done\n"
        "eval \"set -- $last\"\n"
        "{ printf ssh; for w in \"$@\"; do printf ' [%s]' \"$w\"; done; echo; } >>\"$LOG\"\n");
    write_file(bin + "/scp", "#!/bin/sh\necho \"scp $*\" >>\"$LOG\"\n");
    std::filesystem::permissions(bin + "/ssh", std::filesystem::perms::owner_all);
    std::filesystem::permissions(bin + "/scp", std::filesystem::perms::owner_all);
  }
  std::string env() const {
    return "PATH=" + shell_quote(bin) + ":\"$PATH\" LOG=" + shell_quote(log) + " ";
  }
};

std::string deploy_script() {
  return shell_quote(source_dir() + "/tools/deploy.sh");
}

TEST(Deploy, DryRunPrintsEveryStepAndTouchesNothing) {
  // GIVEN a binary and a config to deploy, and ssh/scp stand-ins that log any call
  FakeRemote remote;
  write_file(remote.dir.file("vtolpilot"), "binary");
  write_file(remote.dir.file("site.xml"), "<vtolpilot/>");
  // WHEN deploy.sh runs with --dry-run
  const CommandResult result =
      run_command(remote.env() + deploy_script() + " pandaboard --user pilot --dry-run --binary " +
                  shell_quote(remote.dir.file("vtolpilot")) + " --config " +
                  shell_quote(remote.dir.file("site.xml")));
  // THEN it succeeds, printing the copy, the installs and the systemd steps in order
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const std::vector<std::string> steps = {
      "+ ssh pilot@pandaboard 'mkdir -m 0700 /tmp/vtolpilot-deploy.",
      "+ scp " + remote.dir.file("vtolpilot") + " " + remote.dir.file("site.xml"),
      "'sudo install -m 0755 /tmp/vtolpilot-deploy.",
      "'sudo mv -f /usr/local/bin/.vtolpilot.new /usr/local/bin/vtolpilot'",
      "/site.xml /etc/vtolpilot/vtolpilot.xml'",
      "/etc/sysusers.d/vtolpilot.conf'",
      "/etc/systemd/system/vtolpilot.service'",
      "'sudo systemd-sysusers /etc/sysusers.d/vtolpilot.conf'",
      "'sudo systemctl daemon-reload'",
      "'sudo systemctl enable vtolpilot.service'",
      "'sudo systemctl restart vtolpilot.service'",
      "deploy.sh: dry run",
  };
  std::size_t from = 0;
  for (const std::string& step : steps) {
    const auto at = result.output.find(step, from);
    EXPECT_NE(at, std::string::npos) << "missing or out of order: " << step << "\n"
                                     << result.output;
    if (at != std::string::npos) from = at;
  }
  // AND neither ssh nor scp was called
  EXPECT_FALSE(std::filesystem::exists(remote.log)) << read_file(remote.log);
}

TEST(Deploy, DryRunWithoutConfigKeepsTheBoardsConfig) {
  // GIVEN no --config
  FakeRemote remote;
  write_file(remote.dir.file("vtolpilot"), "binary");
  // WHEN deploy.sh runs with --dry-run as root on the board
  const CommandResult result =
      run_command(remote.env() + deploy_script() + " root@board --dry-run --no-start --binary " +
                  shell_quote(remote.dir.file("vtolpilot")));
  // THEN the shipped config (config/pandaboard.xml) is installed beside the board's, copied
  // only where there is none,
  // without sudo (root login), and the service is not restarted
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_TRUE(contains(result.output, "/pandaboard.xml /etc/vtolpilot/vtolpilot.xml.dist'"))
      << result.output;
  EXPECT_TRUE(contains(result.output, "test -e /etc/vtolpilot/vtolpilot.xml || cp"))
      << result.output;
  EXPECT_FALSE(contains(result.output, "sudo")) << result.output;
  EXPECT_FALSE(contains(result.output, "systemctl restart")) << result.output;
  EXPECT_TRUE(contains(result.output, "systemctl enable vtolpilot.service")) << result.output;
}

TEST(Deploy, RemoteCommandsArriveAsTheSameWords) {
  // GIVEN a config whose file name has a space and a quote, and ssh/scp stand-ins
  FakeRemote remote;
  write_file(remote.dir.file("vtolpilot"), "binary");
  write_file(remote.dir.file("it's my.xml"), "<vtolpilot/>");
  // WHEN deploy.sh really runs (against the stand-ins)
  const CommandResult result =
      run_command(remote.env() + deploy_script() + " board --port 2222 --binary " +
                  shell_quote(remote.dir.file("vtolpilot")) + " --config " +
                  shell_quote(remote.dir.file("it's my.xml")));
  // THEN the remote shell splits each command back into the words deploy.sh meant
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const std::string calls = read_file(remote.log);
  EXPECT_TRUE(contains(calls, "scp -P 2222 " + remote.dir.file("vtolpilot"))) << calls;
  EXPECT_TRUE(contains(calls, "/it's my.xml] [/etc/vtolpilot/vtolpilot.xml]")) << calls;
  EXPECT_TRUE(contains(calls, "ssh [sudo] [systemctl] [enable] [vtolpilot.service]")) << calls;
  EXPECT_TRUE(contains(calls, "ssh [sudo] [systemctl] [restart] [vtolpilot.service]")) << calls;
  // AND the files go to the directory that was made for them, which is removed at the end
  const auto mkdir_at = calls.find("ssh [mkdir] [-m] [0700] [");
  ASSERT_NE(mkdir_at, std::string::npos) << calls;
  const auto dir_start = mkdir_at + std::string("ssh [mkdir] [-m] [0700] [").size();
  const std::string staging = calls.substr(dir_start, calls.find(']', dir_start) - dir_start);
  EXPECT_TRUE(contains(calls, "board:" + staging + "/")) << calls;
  EXPECT_TRUE(contains(calls, "ssh [rm] [-rf] [" + staging + "]")) << calls;
}

TEST(Deploy, InstallLibsNamesTheRuntimePackagesOfTheBinary) {
  // GIVEN the binary built here, which links OpenCV, TinyXML-2, LibSerial, libsystemd and libi2c
  FakeRemote remote;
  write_file(remote.dir.file("site.xml"), "<vtolpilot/>");
  // WHEN deploy.sh --install-libs runs dry
  const CommandResult result = run_command(
      remote.env() + deploy_script() + " board --dry-run --install-libs --binary " +
      shell_quote(test::binary_path()) + " --config " + shell_quote(remote.dir.file("site.xml")));
  // THEN the board is asked for their Debian runtime packages, and not for the C runtime
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::set<std::string> packages;
  for (const std::string& line : lines_of(result.output)) {
    if (!contains(line, "apt-get install -y --no-install-recommends")) continue;
    std::istringstream words(line);
    for (std::string word; words >> word;) {
      if (word.back() == '\'') word.pop_back();  // the remote command's closing quote
      packages.insert(word);
    }
  }
  for (const char* package :
       {"libopencv-core406", "libtinyxml2-9", "libserial1", "libsystemd0", "libi2c0"}) {
    EXPECT_EQ(packages.count(package), 1u) << package << "\n" << result.output;
  }
  for (const char* base : {"libc6", "libstdc++6", "libgcc-s1"}) {
    EXPECT_EQ(packages.count(base), 0u) << base << "\n" << result.output;
  }
}

TEST(Deploy, RejectsAMissingHost) {
  // GIVEN no HOST argument
  // WHEN deploy.sh runs
  const CommandResult result = run_command(deploy_script() + " --dry-run");
  // THEN it refuses with a usage error
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_TRUE(contains(result.output, "no HOST given")) << result.output;
}

}  // namespace
}  // namespace vtol
