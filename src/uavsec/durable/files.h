#ifndef UAVSEC_DURABLE_FILES_H_
#define UAVSEC_DURABLE_FILES_H_

// Whole files read and written durably: text files published atomically (TempPath), bounded
// reads of regular files, and byte copies whose identity tells whether the source changed since.

#include <cstdint>
#include <string>
#include <vector>

#include "uavsec/durable/temporary.h"

namespace uavsec::durable {

// Writes `text` to `path` atomically (TempPath); every step (write, fsync, close, rename) is
// checked, and a failure throws FileError naming `path` and the system's reason.
void WriteTextFileAtomically(const std::string& path, const std::string& text);
// The contents of the regular file `path` (scenario, campaign and identity files), at most
// `max_bytes`: a device (/dev/zero), FIFO or oversized file is a FileError naming it, never an
// endless read. `what` names the file's role in messages.
std::string ReadTextFile(const std::string& path, const std::string& what,
                         std::uint64_t max_bytes = 1 << 20);
// The same, but publishes only if `path` does not exist yet (TempPath::PublishIfAbsent);
// returns whether it did.
bool WriteTextFileIfAbsent(const std::string& path, const std::string& text);

// Byte-for-byte copy of `source` to the temporary `temp`, created exclusively (errors name
// `source`); returns the identity of what was copied, for Unchanged().
struct FileIdentity {
  std::uint64_t device = 0, inode = 0, size = 0, mtime_ns = 0, content_hash = 0;
  bool operator==(const FileIdentity&) const = default;
};
FileIdentity CopyFileContents(const std::string& source, TempPath& temp);
// The identity of the file now at `path` (content hash included).
FileIdentity IdentityOf(const std::string& path);

// Throws InputError naming `option` when the output path `out` is one of `inputs` (files or
// directories) or lies inside one, symlinks and relative paths resolved: an output never
// overwrites an input.
void CheckOutputOutsideInputs(const std::string& option, const std::string& out,
                              const std::vector<std::string>& inputs);

}  // namespace uavsec::durable

#endif  // UAVSEC_DURABLE_FILES_H_
