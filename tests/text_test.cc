#include "uavsec/text.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>

#include "uavsec/durable/temporary.h"
#include "uavsec/error.h"
#include "uavsec/printable.h"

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
  const std::string tag = durable::HostTag(), pid = std::to_string(dead);
  const std::string other_tag = tag == "00000000" ? "00000001" : "00000000";
  EXPECT_EQ(durable::DeadLocalTemporaryOf("job-000001.h5." + tag + "-" + pid + "-7.partial"),
            "job-000001.h5");
  // Outputs may hold dots and dashes themselves.
  EXPECT_EQ(durable::DeadLocalTemporaryOf("a.b-c." + tag + "-" + pid + "-123456.partial"), "a.b-c");
  // The random part has up to 18 digits.
  EXPECT_EQ(
      durable::DeadLocalTemporaryOf("x.h5." + tag + "-" + pid + "-123456789012345678.partial"),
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
    EXPECT_EQ(durable::DeadLocalTemporaryOf(name), std::nullopt) << name;
  }
}

// Well-formed UTF-8 is Unicode's Table 3-7; an ill-formed byte is escaped on its own, as Python's
// bytes.decode("utf-8", "backslashreplace") does (the expectations agree with it).
TEST(Printable, EscapesControlsAndInvalidUtf8AndNothingElse) {
  using namespace std::string_literals;
  struct Case {
    std::string in, printable, valid_utf8;
  };
  const Case cases[] = {
      {"plain ASCII, a\\b", "plain ASCII, a\\b", "plain ASCII, a\\b"},
      {"a\tb\nc\r", "a\\x09b\\x0ac\\x0d", "a\tb\nc\r"},
      {"4\0"s
       "2",
       "4\\x002",
       "4\0"s
       "2"},
      {"\x1b[31m\x7f", "\\x1b[31m\\x7f", "\x1b[31m\x7f"},
      {"caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80", "caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80",
       "caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80"},                   // 2, 3 and 4 bytes
      {"caf\xe9", "caf\\xe9", "caf\\xe9"},                             // Latin-1
      {"\xc2\x9b\xc2\xa0", "\\xc2\\x9b\xc2\xa0", "\xc2\x9b\xc2\xa0"},  // C1 CSI; NBSP is no control
      {"\xc0\xaf", "\\xc0\\xaf", "\\xc0\\xaf"},                        // overlong '/'
      {"\xed\xa0\x80", "\\xed\\xa0\\x80", "\\xed\\xa0\\x80"},          // a surrogate
      {"\xf4\x90\x80\x80", "\\xf4\\x90\\x80\\x80", "\\xf4\\x90\\x80\\x80"},  // above U+10FFFF
      {"\xe2\x82", "\\xe2\\x82", "\\xe2\\x82"},                              // cut short
      {"\x80x", "\\x80x", "\\x80x"},  // a lone continuation byte
  };
  for (const Case& c : cases) {
    EXPECT_EQ(text::Printable(c.in), c.printable) << c.in;
    EXPECT_EQ(text::ValidUtf8(c.in), c.valid_utf8) << c.in;
    // A message built from escaped parts is not escaped again.
    EXPECT_EQ(text::Printable(c.printable), c.printable) << c.in;
  }
}

TEST(Printable, ErrorMessagesAreOneWholeLine) {
  using namespace std::string_literals;
  const InputError input(
      "key 't_s' = '4\0"s
      "2' in 'a\nb.ini'");
  EXPECT_EQ(std::string(input.what()), "key 't_s' = '4\\x002' in 'a\\x0ab.ini'");
  const FileError file("cannot read 'caf\xe9.ini'");
  EXPECT_EQ(std::string(file.what()), "cannot read 'caf\\xe9.ini'");
}

}  // namespace
}  // namespace uavsec
