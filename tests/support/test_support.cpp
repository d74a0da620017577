#include "support/test_support.hpp"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace vtol::test {

TempDir::TempDir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "vtolpilot-test-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

void write_file(const std::string& path, const std::string& content) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream out(path, std::ios::binary);
  out << content;
}

CommandResult run_command(const std::string& command_line) {
  CommandResult result;
  FILE* pipe = popen((command_line + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> chunk{};
  std::size_t n = 0;
  while ((n = fread(chunk.data(), 1, chunk.size(), pipe)) > 0)
    result.output.append(chunk.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::vector<std::string> binary_argv() {
  std::vector<std::string> words;
  std::istringstream launcher(VTOL_BINARY_LAUNCHER);
  for (std::string word; launcher >> word;) words.push_back(word);
  words.push_back(VTOL_BINARY);
  return words;
}

std::string binary_command() {
  std::string command;
  for (const std::string& word : binary_argv()) command += (command.empty() ? "" : " ") + word;
  return command;
}

std::string binary_path() {
  return VTOL_BINARY;
}
std::string source_dir() {
  return VTOL_SOURCE_DIR;
}
std::string data_dir() {
  return VTOL_TEST_DATA_DIR;
}

}  // namespace vtol::test
