#include "uavsec/h5/seal.h"

#include <algorithm>
#include <array>
#include <string_view>
#include <vector>

#include "uavsec/error.h"
#include "uavsec/h5/contents.h"
#include "uavsec/sha256.h"

namespace uavsec::seal {
namespace {

// Attributes the digest leaves out: the seal itself, and the HDF5 dimension-scale bookkeeping,
// whose bytes are object references (file addresses, which a copy changes); which scales are
// attached is covered instead (Scales).
constexpr std::array<std::string_view, 5> kUnsealedAttributes = {kSealAttribute, "DIMENSION_LIST",
                                                                 "REFERENCE_LIST", "CLASS", "NAME"};

constexpr std::string_view kDomain = "uavsec content seal 1";
constexpr int kMaxDepth = 16;  // as h5::VerifyContents

void AppendWord(std::string& out, std::uint64_t x) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((x >> (8 * i)) & 0xff));
}

void AppendString(std::string& out, std::string_view s) {
  AppendWord(out, s.size());
  out.append(s);
}

void AppendValue(std::string& out, const h5::RawContents& v) {
  AppendString(out, h5::TypeName(v.type));
  AppendWord(out, v.dims.size());
  for (std::uint64_t d : v.dims) AppendWord(out, d);
  if (v.type == h5::TypeClass::kString) {
    AppendWord(out, v.strings.size());
    for (const std::string& s : v.strings) AppendString(out, s);
  } else {
    AppendWord(out, v.numbers.size() / 8);
    out.append(v.numbers);
  }
}

std::vector<std::string> Sorted(std::vector<std::string> names) {
  std::sort(names.begin(), names.end());
  return names;
}

void AppendAttributes(std::string& out, const h5::Object& obj) {
  for (const std::string& name : Sorted(h5::ListAttributes(obj))) {
    if (std::find(kUnsealedAttributes.begin(), kUnsealedAttributes.end(), name) !=
        kUnsealedAttributes.end()) {
      continue;
    }
    out.push_back('A');
    AppendString(out, name);
    AppendValue(out, h5::ReadAttributeContents(obj, name));
  }
}

void AppendScales(std::string& out, const h5::DimensionScales& scales) {
  AppendWord(out, scales.is_scale ? 1 : 0);
  AppendWord(out, scales.attached.size());
  for (const std::vector<std::string>& names : scales.attached) {
    AppendWord(out, names.size());
    for (const std::string& name : names) AppendString(out, name);
  }
}

// Whether a group must carry a seal: of a sealed format version, its own or inherited. A
// format_version that is not an integer is no version uavsec wrote, so it cannot exempt a group.
bool SealRequired(const h5::Object& group, bool inherited) {
  if (!h5::HasAttribute(group, "format_version")) return inherited;
  const h5::TypeClass type = h5::AttributeType(group, "format_version", /*scalar=*/false);
  if (type != h5::TypeClass::kSigned && type != h5::TypeClass::kUnsigned) return true;
  return h5::ReadIntAttribute(group, "format_version") >= kFirstSealedFormatVersion;
}

enum class Mode { kDigest, kSeal, kVerify };

struct Walker {
  Mode mode;
  std::string file;  // for messages

  // The digest of `group` (`path` from the walk's root, "/" for it), sealing or verifying the
  // groups below it first.
  std::string Walk(const h5::Object& group, const std::string& path, bool required, int depth) {
    if (depth > kMaxDepth) {
      throw FileError("'" + file + "': group '" + path + "' is nested too deeply");
    }
    required = SealRequired(group, required);
    std::string bytes;
    AppendString(bytes, kDomain);
    AppendAttributes(bytes, group);
    for (const std::string& name : Sorted(h5::ListChildren(group))) {
      const std::string child_path = (path == "/" ? "" : path + "/") + name;
      if (h5::DescribeChild(group, name).is_group) {
        const std::string child = Walk(h5::OpenGroup(group, name), child_path, required, depth + 1);
        bytes.push_back('G');
        AppendString(bytes, name);
        AppendString(bytes, child);
        continue;
      }
      bytes.push_back('D');
      AppendString(bytes, name);
      AppendValue(bytes, h5::ReadDatasetContents(group, name));
      AppendScales(bytes, h5::DescribeDimensionScales(group, name));
      AppendAttributes(bytes, h5::OpenObject(group, name));
      bytes.push_back('E');
    }
    const std::string digest = Sha256Hex(bytes);
    if (mode == Mode::kSeal) h5::WriteAttribute(group, kSealAttribute, digest);
    if (mode == Mode::kVerify) Check(group, path, required, digest);
    return digest;
  }

  void Check(const h5::Object& group, const std::string& path, bool required,
             const std::string& digest) const {
    const std::string where = "'" + file + "': group '" + path + "'";
    if (!h5::HasAttribute(group, kSealAttribute)) {
      if (!required) return;
      throw FileError(where + " has no " + kSealAttribute +
                      ", which every group of a file of format version 3 or later carries: it "
                      "was changed after uavsec wrote it");
    }
    if (h5::AttributeType(group, kSealAttribute, /*scalar=*/false) != h5::TypeClass::kString ||
        h5::ReadStringAttribute(group, kSealAttribute) != digest) {
      throw FileError(where + " was changed after uavsec wrote it (its " + kSealAttribute +
                      " does not match)");
    }
  }
};

}  // namespace

std::string ContentDigest(const h5::Object& group) {
  return Walker{Mode::kDigest, group.path()}.Walk(group, "/", false, 0);
}

void SealFile(const h5::Object& root) {
  Walker{Mode::kSeal, root.path()}.Walk(root, "/", false, 0);
}

void VerifySeals(const h5::Object& root) {
  Walker{Mode::kVerify, root.path()}.Walk(root, "/", false, 0);
}

}  // namespace uavsec::seal
