#include "uavsec/sha256.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/run_cli.h"
#include "uavsec/error.h"

namespace uavsec {
namespace {

namespace fs = std::filesystem;
using testing::RunCommand;

// SHA-256 against FIPS 180-4's examples and coreutils' sha256sum.

TEST(Sha256, GivesTheDigestsOfTheStandardsExamples) {
  // FIPS 180-4 / NIST CSRC example values (one block, two blocks, the empty message).
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, FileDigestIsSha256sums) {
  const fs::path path = fs::temp_directory_path() / ("uavsec_sha_" + std::to_string(::getpid()));
  {
    std::ofstream out(path, std::ios::binary);
    // Lengths around the padding boundaries (55, 56, 64 bytes) and beyond one read buffer.
    for (int i = 0; i < 200000; ++i) out.put(static_cast<char>((i * 131 + i / 7) & 0xff));
  }
  for (const std::uintmax_t size : {0, 55, 56, 63, 64, 65, 119, 65536, 65537, 200000}) {
    fs::resize_file(path, size);
    const auto r = RunCommand("sha256sum " + path.string() + " | cut -c1-64");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(FileSha256(path.string(), "file") + "\n", r.out) << size << " bytes";
  }
  fs::remove(path);
  EXPECT_THROW(FileSha256(path.string(), "design"), FileError);
}

}  // namespace
}  // namespace uavsec
