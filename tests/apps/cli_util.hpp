#pragma once
// Helpers of the CLI end-to-end tests: run imacatch, fresh folders, read files.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace imacatch::test {

struct CliRun {
  int code;
  std::string out;  // stdout (and stderr unless split)
};

inline CliRun cli(const std::string& args, bool with_stderr = true) {
  const std::string cmd = std::string(IMACATCH_CLI) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = p ? pclose(p) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

inline std::filesystem::path clean_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / ("imacatch_test_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace imacatch::test
