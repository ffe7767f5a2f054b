// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The `lara` command-line runner (apps/cli.hpp has the commands and exit codes).
#include <iostream>
#include <string>
#include <vector>

#include "cli.hpp"

int main(int argc, char** argv) {
  return lara::cli::main(std::vector<std::string>(argv, argv + argc), std::cout, std::cerr);
}
