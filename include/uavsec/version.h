#ifndef UAVSEC_VERSION_H_
#define UAVSEC_VERSION_H_

namespace uavsec {
// Defined in a source generated at every build (cmake/WriteVersion.cmake), so the commit is the
// one the library was built from, with "-dirty" when tracked files had uncommitted changes.
extern const char* const kVersion;
extern const char* const kGitCommit;
}  // namespace uavsec

#endif  // UAVSEC_VERSION_H_
