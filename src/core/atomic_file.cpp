// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/core/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "lara/core/check.hpp"

namespace lara {
namespace {

[[noreturn]] void fail(const std::string& path, const char* what, int error) {
  throw std::runtime_error("cannot write '" + quote_for_message(path) + "': " + what + ": " + std::strerror(error) +
                           " (an earlier file of that name is unchanged)");
}

// The whole of `data` into a new file `tmp`, synced to the disk, so that the rename that follows
// exposes either the old file or the complete new one, even across a crash.
void write_all(const std::string& tmp, const std::string& path, const std::string& data) {
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(path, "cannot create its temporary file", errno);
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : EIO;
      ::close(fd);
      fail(path, "writing failed", error);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    fail(path, "syncing failed", error);
  }
  if (::close(fd) != 0) fail(path, "closing failed", errno);
}

}  // namespace

void write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& write) {
  // pid and a counter: threads of one process writing one path never share a temporary file.
  static std::atomic<unsigned> counter{0};
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  try {
    std::ostringstream out;
    write(out);
    if (!out) throw std::runtime_error("cannot write '" + quote_for_message(path) + "': formatting its content failed");
    write_all(tmp, path, out.str());
    if (std::rename(tmp.c_str(), path.c_str()) != 0) fail(path, "renaming its temporary file failed", errno);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
}

void write_text_atomic(const std::string& path, const std::string& content) {
  write_file_atomic(path, [&](std::ostream& out) { out << content; });
}

}  // namespace lara
