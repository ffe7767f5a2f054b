// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Whole-file writes that never leave a half-written result behind.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>

namespace lara {

/// Calls `write` on an in-memory stream, writes the result to `<path>.tmp.<pid>.<n>`, syncs and
/// closes it, then renames it onto `path` (atomic on POSIX file systems). On any failure — an
/// exception from `write`, a full disk, a file-size limit (the lara program ignores SIGXFSZ so
/// that this is an error, not a kill), a read-only folder — the temporary file is removed,
/// `path` is left as it was, and std::runtime_error names the path and the system's reason.
void write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& write);

/// write_file_atomic with a string as the whole content.
void write_text_atomic(const std::string& path, const std::string& content);

}  // namespace lara
