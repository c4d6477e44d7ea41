#ifndef UAVSEC_H5_SEAL_H_
#define UAVSEC_H5_SEAL_H_

// The content seal: every group of a file uavsec writes carries the SHA-256 of its contents (its
// attributes, its datasets with theirs, its child groups' seals), so that a file edited after
// uavsec wrote it (with h5py or any tool) is refused by every reader. It guards against edits,
// not forgery: anyone can recompute it. docs/formats.md ("Content seal") defines the digest;
// analysis/uavsec_analysis/seal.py is an independent implementation.

#include <cstdint>
#include <string>

#include "uavsec/h5/hdf5_interface.h"

namespace uavsec::seal {

// The attribute holding a group's seal (64 lowercase hex digits).
inline constexpr const char* kSealAttribute = "content_sha256";
// From this format version on, every group of a file is sealed.
inline constexpr std::int64_t kFirstSealedFormatVersion = 3;

// The digest of `group`'s contents, 64 hex digits; independent of where the group lies, so a
// group copied into another file (a merged campaign's jobs) keeps its seal.
std::string ContentDigest(const h5::Object& group);

// Writes the seal of `root` and of every group below it, children first: the writers' last step
// before a file is published.
void SealFile(const h5::Object& root);

// Throws FileError naming the file and the group unless every seal below and at `root` matches
// its group's contents and every group of format version >= kFirstSealedFormatVersion (its own
// `format_version` or its nearest ancestor's) carries one. A reader calls it through
// h5::VerifyContents (h5/verify.h).
void VerifySeals(const h5::Object& root);

}  // namespace uavsec::seal

#endif  // UAVSEC_H5_SEAL_H_
