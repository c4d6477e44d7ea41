#include "uavsec/text.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>

#include "uavsec/io/hdf5_interface.h"

namespace uavsec {
namespace {

TEST(Text, ConsumeDigitsTakesOnlyRunsOfTheAllowedLength) {
  struct Case {
    std::string_view in;
    std::size_t min, max;
    std::optional<std::int64_t> value;
    std::string_view rest;
  };
  const Case cases[] = {
      {"000012.h5", 6, 7, 12, ".h5"},
      {"0000123.h5", 6, 7, 123, ".h5"},
      {"00001.h5", 6, 7, std::nullopt, "00001.h5"},
      {"12345678", 6, 7, std::nullopt, "12345678"},
      {"7-of-9", 1, 7, 7, "-of-9"},
      {"", 1, 7, std::nullopt, ""},
      {"x1", 1, 7, std::nullopt, "x1"},
      {"999999999999999999", 1, 18, 999999999999999999, ""},
  };
  for (const Case& c : cases) {
    std::string_view s = c.in;
    EXPECT_EQ(text::ConsumeDigits(s, c.min, c.max), c.value) << c.in;
    EXPECT_EQ(s, c.rest) << c.in;
  }
}

TEST(Text, JobIdsAreSixOrSevenDigitsBetweenThePrefixAndTheSuffix) {
  EXPECT_EQ(text::JobIdOf("job-000000.h5", ".h5"), 0);
  EXPECT_EQ(text::JobIdOf("job-000042.h5", ".h5"), 42);
  EXPECT_EQ(text::JobIdOf("job-1234567.h5", ".h5"), 1234567);
  EXPECT_EQ(text::JobIdOf("job-000042", ""), 42);
  for (const char* name : {"job-00042.h5", "job-12345678.h5", "job-000042.h5x", "xjob-000042.h5",
                           "job-00004a.h5", "job-000042", "job-.h5", "Job-000042.h5", ""}) {
    EXPECT_EQ(text::JobIdOf(name, ".h5"), std::nullopt) << name;
  }
  EXPECT_EQ(text::JobIdOf("job-000042.h5", ""), std::nullopt);
}

TEST(Text, OnlyTemporariesOfDeadLocalProcessesNameTheirOutput) {
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const std::string tag = h5::HostTag(), pid = std::to_string(dead);
  const std::string other_tag = tag == "00000000" ? "00000001" : "00000000";
  EXPECT_EQ(h5::DeadLocalTemporaryOf("job-000001.h5." + tag + "-" + pid + "-7.partial"),
            "job-000001.h5");
  // Outputs may hold dots and dashes themselves.
  EXPECT_EQ(h5::DeadLocalTemporaryOf("a.b-c." + tag + "-" + pid + "-123456.partial"), "a.b-c");
  // The random part has up to 18 digits.
  EXPECT_EQ(h5::DeadLocalTemporaryOf("x.h5." + tag + "-" + pid + "-123456789012345678.partial"),
            "x.h5");
  for (const std::string& name : {
           "job-000001.h5." + other_tag + "-" + pid + "-7.partial",  // another host
           "job-000001.h5." + tag + "-" + std::to_string(::getpid()) + "-7.partial",  // alive
           "." + tag + "-" + pid + "-7.partial",                                      // no output
           "job-000001.h5." + tag + "-" + pid + "-1234567890123456789.partial",       // 19 digits
           "job-000001.h5." + tag + "-" + pid + "-.partial",                          // no counter
           "job-000001.h5." + tag + "-12345678901-7.partial",    // 11-digit pid
           "job-000001.h5." + tag + "-0-7.partial",              // pid 0
           "job-000001.h5." + tag + "-" + pid + "-7.partial.x",  // not the suffix
           "job-000001.h5" + tag + "-" + pid + "-7.partial",     // no dot before the tag
           "job-000001.h5." + tag + pid + "-7.partial",          // no dash after it
       }) {
    EXPECT_EQ(h5::DeadLocalTemporaryOf(name), std::nullopt) << name;
  }
}

}  // namespace
}  // namespace uavsec
