// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The `lara` command line as a function, so that tests can run it in-process (after
/// registering entries of their own) and read what it prints.
///
/// Exit codes: 0 success, 1 a run failed (I/O, numerical), 2 bad usage or input (unknown
/// problem, agent or option; a bad value or experiment file), 130 interrupted (Ctrl-C; finish
/// with --resume).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace lara::cli {

/// Runs the command line `args` (args[0] is the program name) and returns its exit code;
/// normal output goes to `out`, errors and progress to `err`.
int main(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace lara::cli
