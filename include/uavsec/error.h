#ifndef UAVSEC_ERROR_H_
#define UAVSEC_ERROR_H_

#include <stdexcept>
#include <string>

#include "uavsec/printable.h"

namespace uavsec {

// The messages of these errors are made one line (text::Printable): a file name or a value quoted
// in one cannot break the line or end what() early with a NUL byte, and what() is valid UTF-8.

// Bad user input: a key, a value or a file that cannot be accepted. The message is one line that
// names the parameter and the allowed range. Front ends map it to kExitInvalidInput.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(text::Printable(message)) {}
};

// A file that is missing, unreadable, truncated or not of the expected uavsec format.
class FileError : public std::runtime_error {
 public:
  explicit FileError(const std::string& message) : std::runtime_error(text::Printable(message)) {}
};

// A limit of the environment the work cannot run within: too small a stack (ulimit -s), threads
// that cannot be started (ulimit -v, ulimit -u). Front ends map it to kExitFile, as they map
// std::bad_alloc: neither is the user's input nor a bug.
class ResourceError : public std::runtime_error {
 public:
  explicit ResourceError(const std::string& message)
      : std::runtime_error(text::Printable(message)) {}
};

// Exit codes of the command-line programs (documented in docs/cli.md).
inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;
inline constexpr int kExitInvalidInput = 2;
inline constexpr int kExitFile = 3;
inline constexpr int kExitJobsFailed = 4;

}  // namespace uavsec

#endif  // UAVSEC_ERROR_H_
