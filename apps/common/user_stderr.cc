#include "apps/common/user_stderr.h"

#include <errno.h>
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <iostream>
#include <streambuf>

namespace activecal::app {
namespace {

std::atomic<int> g_fd{2};
static_assert(std::atomic<int>::is_always_lock_free, "the handler reads the descriptor");

// Unbuffered: every put goes straight to the descriptor, so the buffer keeps
// no state that two threads could race on, and a line written before an
// _exit is never left in a buffer.
class FdBuffer : public std::streambuf {
 protected:
  int_type overflow(int_type c) override {
    if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
    const char ch = traits_type::to_char_type(c);
    WriteUserStderr(&ch, 1);
    return c;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    WriteUserStderr(s, static_cast<size_t>(n));
    return n;
  }
};

}  // namespace

void BindUserStderr() {
  if (g_fd.load() != 2) return;
  const int fd = ::fcntl(2, F_DUPFD_CLOEXEC, 3);
  if (fd < 0) return;  // fd 2 itself, as before
  g_fd.store(fd);
  // Never destroyed: std::ios_base::Init's destructor flushes std::cerr at
  // exit, after every static of ours is gone, so a static buffer would be
  // flushed dead (ASan: SEGV in ostream::flush). Reachable to the end, so
  // not a leak either.
  static FdBuffer* const buffer = new FdBuffer;
  std::cerr.flush();
  std::cerr.rdbuf(buffer);
}

int UserStderrFd() { return g_fd.load(); }

void WriteUserStderr(const char* text, size_t size) {
  const int fd = g_fd.load();
  while (size > 0) {
    const ssize_t n = ::write(fd, text, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return;  // stderr closed or full: nothing better to do with a message
    }
    text += n;
    size -= static_cast<size_t>(n);
  }
}

}  // namespace activecal::app
