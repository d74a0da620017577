// Helpers for tests: a temporary directory removed at scope exit, whole-file read/write, and
// running the vtolpilot binary.
#pragma once

#include <string>
#include <vector>

namespace vtol::test {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

std::string read_file(const std::string& path);
void write_file(const std::string& path, const std::string& content);

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};
// Runs a shell command line (for tests of the CLI binary), capturing its output.
CommandResult run_command(const std::string& command_line);

// The words that start the built binary: its path, behind the emulator in a cross build
// ("/usr/bin/qemu-arm -L <tree> <path>"). binary_command() joins them for run_command().
std::vector<std::string> binary_argv();
std::string binary_command();

// Path of the built binary, the source tree and the test data folder.
std::string binary_path();
std::string source_dir();
std::string data_dir();

}  // namespace vtol::test
