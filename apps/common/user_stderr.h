// The programs' own stderr, kept apart from fd 2.
//
// Image decoding silences fd 2 while OpenCV's PNG and JPEG readers run
// (estimation/detection/image_file.cc: libpng and libjpeg print their own
// lines, and our warning already names the image). fd 2 is the process's,
// so while any thread decodes, every other write to fd 2 is lost too: a
// warning from the main thread, or the interrupt handler's one line (a
// SIGTERM during the report's overlays ended the run with exit 143 and an
// empty stderr). So app::Init duplicates the user's stderr once, before
// anything runs, and the programs write their lines to that duplicate:
// std::cerr is rebound to it, the interrupt handler and UserStderr() write
// to it. Libraries that print to fd 2 by themselves (libpng, libjpeg, glog)
// are the only writers the silencing reaches.
#ifndef ACTIVECAL_APPS_COMMON_USER_STDERR_H_
#define ACTIVECAL_APPS_COMMON_USER_STDERR_H_

#include <cstddef>
#include <string>

namespace activecal::app {

// Duplicates fd 2 (close-on-exec, so children keep their own fd 2) and
// rebinds std::cerr to the duplicate. Idempotent. Where the duplicate cannot
// be made (no free descriptor), fd 2 itself is used.
void BindUserStderr();

// The descriptor the programs' lines go to: the duplicate, or 2 before
// BindUserStderr. Async-signal-safe to read.
int UserStderrFd();

// Writes all of `text` to UserStderrFd() (retrying short writes and EINTR);
// async-signal-safe. For code that printed with fprintf(stderr, ...).
void WriteUserStderr(const char* text, size_t size);
inline void WriteUserStderr(const std::string& text) { WriteUserStderr(text.data(), text.size()); }

}  // namespace activecal::app

#endif  // ACTIVECAL_APPS_COMMON_USER_STDERR_H_
