#ifndef UAVSEC_SHA256_H_
#define UAVSEC_SHA256_H_

#include <string>
#include <string_view>

// SHA-256 (FIPS 180-4), for the provenance of imported designs: a file's digest names its exact
// contents, so a design file changed between two runs of a campaign is detected.
namespace uavsec {

// The digest of `bytes`, 64 lowercase hex digits.
std::string Sha256Hex(std::string_view bytes);
// The digest of the regular file `path`; throws FileError naming it (`what`: its role) when it
// cannot be read.
std::string FileSha256(const std::string& path, const std::string& what);

}  // namespace uavsec

#endif  // UAVSEC_SHA256_H_
