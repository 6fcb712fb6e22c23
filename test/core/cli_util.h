#pragma once
/// \file cli_util.h
/// \brief Runs cr_cli (path from CMake) and captures its exit code and combined output, for the CLI tests.

#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace continuum_avoidance {
namespace test {

/// \brief Exit code and stdout + stderr of one cr_cli run.
struct CliResult {
  int code;
  std::string out;
};

/// \brief Runs `cr_cli ARGS` (a shell command line) and waits for it.
inline CliResult runCli(const std::string& args) {
  const std::string cmd = std::string(CR_CLI_PATH) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  return {WEXITSTATUS(status), out};
}

}  // namespace test
}  // namespace continuum_avoidance
