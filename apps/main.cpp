// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The `lara` command-line runner (apps/cli.hpp has the commands and exit codes).
#include <csignal>
#include <iostream>
#include <string>
#include <vector>

#include "cli.hpp"

int main(int argc, char** argv) {
  // A file-size limit (ulimit -f) then fails the write with EFBIG, which lara reports and
  // survives, instead of killing the process halfway through a results file.
  std::signal(SIGXFSZ, SIG_IGN);
  return lara::cli::main(std::vector<std::string>(argv, argv + argc), std::cout, std::cerr);
}
