#include <cinttypes>
#include <cstdio>
#include <iostream>

#include "cli.h"
#include "uavsec/error.h"
#include "uavsec/io/hdf5_interface.h"

namespace uavsec::cli {
namespace {

void PrintAttributes(const h5::Object& obj, const std::string& indent) {
  for (const std::string& name : h5::ListAttributes(obj)) {
    std::string value;
    try {
      value = h5::ReadStringAttribute(obj, name);
    } catch (const FileError&) {
      char buffer[64];
      try {
        // Integers exactly (64-bit seeds do not survive a double): signed ones that are negative
        // as such, all others (unsigned, or signed >= 0) through their unsigned reading.
        const std::uint64_t u = h5::ReadUint64Attribute(obj, name);
        const std::int64_t i = h5::ReadIntAttribute(obj, name);
        if (i < 0) {
          std::snprintf(buffer, sizeof buffer, "%" PRId64, i);
        } else {
          std::snprintf(buffer, sizeof buffer, "%" PRIu64, u);
        }
      } catch (const FileError&) {
        std::snprintf(buffer, sizeof buffer, "%.10g", h5::ReadDoubleAttribute(obj, name));
      }
      value = buffer;
    }
    std::printf("%s%-28s %s\n", indent.c_str(), name.c_str(), value.c_str());
  }
}

void PrintTree(const h5::Object& group, const std::string& indent, int depth) {
  for (const std::string& child : h5::ListChildren(group)) {
    bool is_group = false;
    try {
      const h5::Object g = h5::OpenGroup(group, child);
      is_group = true;
      std::printf("%s%s/\n", indent.c_str(), child.c_str());
      if (depth < 3) {
        PrintAttributes(g, indent + "    ");
        PrintTree(g, indent + "  ", depth + 1);
      }
    } catch (const FileError&) {
    }
    if (!is_group) {
      std::string shape;
      try {
        const h5::DoubleArray a = h5::ReadDoubleDataset(group, child);
        for (size_t i = 0; i < a.dims.size(); ++i)
          shape += (i ? " x " : "") + std::to_string(a.dims[i]);
      } catch (const FileError&) {  // a string dataset
        shape = std::to_string(h5::ReadStringDataset(group, child).size()) + " strings";
      }
      std::printf("%s%-28s [%s]\n", indent.c_str(), child.c_str(), shape.c_str());
    }
  }
}

}  // namespace

int InfoCommand(const std::vector<std::string>& args) {
  po::options_description options("uavsec info FILE");
  options.add_options()("help,h", "print this help")("file", po::value<std::string>(), "HDF5 file");
  po::positional_options_description positional;
  positional.add("file", 1);
  po::variables_map vm;
  if (!ParseCommand(args, options, positional, &vm)) return kExitOk;
  if (!vm.count("file")) throw InputError("usage: uavsec info FILE");
  const std::string path = vm["file"].as<std::string>();
  const h5::Object root = h5::OpenFile(path, /*writable=*/false);
  h5::VerifyContents(root);
  if (!h5::HasAttribute(root, "format")) {
    throw FileError("'" + path + "' is an HDF5 file but not a uavsec file (no 'format' attribute)");
  }
  std::printf("%s\n", path.c_str());
  PrintAttributes(root, "  ");
  PrintTree(root, "  ", 0);
  return kExitOk;
}

}  // namespace uavsec::cli
