#ifndef UAVSEC_TESTS_SUPPORT_H5_COMPARE_H_
#define UAVSEC_TESTS_SUPPORT_H5_COMPARE_H_

#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "uavsec/h5/hdf5_interface.h"

namespace uavsec::testing {

// Asserts that every dataset below `a` exists below `b` with bit-identical contents and vice
// versa (numbers compared exactly; string datasets as strings). Attributes are not compared:
// they carry wall times and hosts; nor is summary/solve_time_s, the planning times. Returns the
// number of datasets compared.
inline int ExpectSameDatasets(const h5::Object& a, const h5::Object& b,
                              const std::string& where = "") {
  int compared = 0;
  const auto names = h5::ListChildren(a);
  EXPECT_EQ(names, h5::ListChildren(b)) << where;
  for (const std::string& name : names) {
    if (!h5::Exists(b, name) || name == "solve_time_s") continue;
    bool group = true;
    h5::Object ga, gb;
    try {
      ga = h5::OpenGroup(a, name);
      gb = h5::OpenGroup(b, name);
    } catch (const std::exception&) {
      group = false;
    }
    if (group) {
      compared += ExpectSameDatasets(ga, gb, where + "/" + name);
      continue;
    }
    try {
      const auto x = h5::ReadDoubleDataset(a, name).data, y = h5::ReadDoubleDataset(b, name).data;
      // Bit patterns, so that a NaN equals itself (and no memcmp on an empty vector's null data).
      EXPECT_TRUE(x.size() == y.size() &&
                  (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0))
          << where << "/" << name;
    } catch (const std::exception&) {
      EXPECT_EQ(h5::ReadStringDataset(a, name), h5::ReadStringDataset(b, name))
          << where << "/" << name;
    }
    ++compared;
  }
  return compared;
}

}  // namespace uavsec::testing

#endif  // UAVSEC_TESTS_SUPPORT_H5_COMPARE_H_
