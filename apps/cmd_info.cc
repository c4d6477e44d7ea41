#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "uavsec/campaign/compare.h"
#include "uavsec/campaign/merge.h"
#include "uavsec/error.h"
#include "uavsec/h5/hdf5_interface.h"
#include "uavsec/h5/seal.h"
#include "uavsec/h5/verify.h"
#include "uavsec/io/design_file.h"
#include "uavsec/io/formats.h"
#include "uavsec/io/job_file.h"
#include "uavsec/model/truth.h"
#include "uavsec/plan/algorithm.h"
#include "uavsec/printable.h"

namespace uavsec::cli {
namespace {

using nlohmann::ordered_json;

// An attribute's value as text: integers exactly (64-bit seeds do not survive a double), signed
// ones that are negative as such, all others (unsigned, or signed >= 0) through their unsigned
// reading.
std::string AttributeText(const h5::Object& obj, const std::string& name) {
  char buffer[64];
  switch (h5::AttributeType(obj, name)) {
    case h5::TypeClass::kString:
      return h5::ReadStringAttribute(obj, name);
    case h5::TypeClass::kSigned:
    case h5::TypeClass::kUnsigned: {
      const std::uint64_t u = h5::ReadUint64Attribute(obj, name);
      const std::int64_t i = h5::ReadIntAttribute(obj, name);
      if (i < 0) {
        std::snprintf(buffer, sizeof buffer, "%" PRId64, i);
      } else {
        std::snprintf(buffer, sizeof buffer, "%" PRIu64, u);
      }
      return buffer;
    }
    default:
      std::snprintf(buffer, sizeof buffer, "%.10g", h5::ReadDoubleAttribute(obj, name));
      return buffer;
  }
}

ordered_json AttributeJson(const h5::Object& obj, const std::string& name) {
  switch (h5::AttributeType(obj, name)) {
    case h5::TypeClass::kString:
      return h5::ReadStringAttribute(obj, name);
    case h5::TypeClass::kSigned:
      return h5::ReadIntAttribute(obj, name);
    case h5::TypeClass::kUnsigned:
      return h5::ReadUint64Attribute(obj, name);
    default: {
      const double v = h5::ReadDoubleAttribute(obj, name);
      // JSON has no infinities or NaN: those are written as strings.
      if (std::isfinite(v)) return v;
      return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
    }
  }
}

std::string ShapeText(const h5::ChildInfo& info) {
  std::string shape;
  for (size_t i = 0; i < info.dims.size(); ++i) {
    shape += (i ? " x " : "") + std::to_string(info.dims[i]);
  }
  if (info.type == h5::TypeClass::kString) {
    return shape + (info.dims.size() == 1 ? " strings" : " (strings)");
  }
  return shape;
}

void PrintAttributes(const h5::Object& obj, const std::string& indent) {
  for (const std::string& name : h5::ListAttributes(obj)) {
    // One line per attribute: a multi-line value (a table, an identity text) shows its newlines
    // as \x0a.
    std::printf("%s%-28s %s\n", indent.c_str(), text::Printable(name).c_str(),
                text::Printable(AttributeText(obj, name)).c_str());
  }
}

void PrintTree(const h5::Object& group, const std::string& indent, int depth) {
  for (const std::string& child : h5::ListChildren(group)) {
    const h5::ChildInfo info = h5::DescribeChild(group, child);
    if (info.is_group) {
      std::printf("%s%s/\n", indent.c_str(), text::Printable(child).c_str());
      if (depth < 3) {
        const h5::Object g = h5::OpenGroup(group, child);
        PrintAttributes(g, indent + "    ");
        PrintTree(g, indent + "  ", depth + 1);
      }
    } else {
      std::printf("%s%-28s [%s]\n", indent.c_str(), text::Printable(child).c_str(),
                  ShapeText(info).c_str());
    }
  }
}

// A group as JSON: its attributes with their values, its datasets with shape, type, units and
// the declared description, its groups nested. No dataset values.
struct JsonWriter {
  std::string format;
  std::vector<std::string> sweep_keys;

  ordered_json Group(const h5::Object& group, const std::string& prefix) const {
    // ordered_json keeps its members in a vector: no references into it across insertions.
    ordered_json attributes = ordered_json::object(), datasets = ordered_json::object(),
                 groups = ordered_json::object();
    for (const std::string& name : h5::ListAttributes(group)) {
      attributes[name] = AttributeJson(group, name);
    }
    for (const std::string& child : h5::ListChildren(group)) {
      const h5::ChildInfo info = h5::DescribeChild(group, child);
      if (info.is_group) {
        groups[child] = Group(h5::OpenGroup(group, child), prefix + child + "/");
        continue;
      }
      ordered_json d = {{"shape", info.dims}, {"type", h5::TypeName(info.type)}};
      const h5::Object set = h5::OpenObject(group, child);
      d["units"] = h5::HasAttribute(set, "units") ? h5::ReadStringAttribute(set, "units") : "";
      const format::FormatEntry* e = format::Find(format, prefix + child, sweep_keys);
      d["description"] = e ? std::string(e->description) : std::string();
      datasets[child] = std::move(d);
    }
    ordered_json out = ordered_json::object();
    out["attributes"] = std::move(attributes);
    out["datasets"] = std::move(datasets);
    out["groups"] = std::move(groups);
    return out;
  }
};

// The registries the Python analysis reads beside the formats: every algorithm and every truth
// key, one object per line.
std::string RegistriesJson() {
  std::string out = ",\n\"algorithms\": [";
  const char* separator = "\n";
  for (const AlgorithmInfo& a : Algorithms()) {
    std::vector<std::string> compared_with;
    for (Algorithm b : a.compared_with) compared_with.push_back(AlgorithmName(b));
    const ordered_json row = {
        {"name", a.name},
        {"description", a.description},
        {"role", a.role == ComparisonRole::kReference ? "reference" : "benchmark"},
        {"compared_with", compared_with},
        {"in_default_campaign", a.in_default_campaign}};
    out += separator + JsonText(row, -1);
    separator = ",\n";
  }
  out += "\n],\n\"truth_keys\": [";
  separator = "\n";
  for (const TruthKey& k : kTruthKeys) {
    const ordered_json row = {{"name", k.name},     {"unit", k.unit},
                              {"min", k.min_value}, {"max", k.max_value},
                              {"step", k.step},     {"description", k.description},
                              {"absent", k.absent}, {"part", k.part}};
    out += separator + JsonText(row, -1);
    separator = ",\n";
  }
  return out + "\n]";
}

// Every file kind's objects with their full paths (what the Python reader reads,
// analysis/uavsec_analysis/formats.json), one object per line so that diffs stay readable, then
// the registries (RegistriesJson).
std::string FormatsJson() {
  std::string out =
      "{\"format_version\": " + std::to_string(format::kDeclaredFormatVersion) + ", \"files\": {";
  const char* kind_separator = "\n";
  for (const char* kind : {"uavsec-design", "uavsec-job", "uavsec-campaign"}) {
    out += kind_separator + JsonText(kind, -1) + ": [";
    kind_separator = ",\n";
    const char* row_separator = "\n";
    for (const format::Part& part : format::PartsOf(kind)) {
      for (const format::FormatEntry& e : part.entries) {
        const ordered_json row = {{"path", part.prefix + std::string(e.name)},
                                  {"kind", e.kind},
                                  {"shape", e.shape},
                                  {"type", e.type},
                                  {"units", e.units},
                                  {"description", e.description},
                                  {"required", e.required}};
        out += row_separator + JsonText(row, -1);
        row_separator = ",\n";
      }
    }
    out += "\n]";
  }
  return out + "\n}" + RegistriesJson() + "}\n";
}

// A job file's contents, and each job of a merged file, as merge and compare check them
// (compare reads every job of a merged file through those checks): throws FileError.
void CheckContentsOf(const h5::Object& root, const std::string& path) {
  const std::string kind = h5::ReadStringAttribute(root, "format"), shown = "'" + path + "'";
  if (kind == kJobFormat) CheckJobContents(root, shown);
  if (kind == kCampaignFormat) CompareMergedFile(path);
  if (kind != kDesignFormat) return;
  if (h5::HasAttribute(root, "job_id")) {
    throw FileError(shown + " is damaged or edited: a job (it has job_id) whose format is '" +
                    kind + "', not '" + kJobFormat + "'");
  }
  CheckDesignAttributes(root, shown);
}

}  // namespace

int InfoCommand(const std::vector<std::string>& args) {
  po::options_description options("uavsec info FILE [--json | --check] | uavsec info --formats");
  options.add_options()("help,h", "print this help")(
      "json", "print the file's attributes and datasets (shapes, types, units) as JSON")(
      "check", "check the file against its declared format; exit 3 on any difference")(
      "formats",
      "print the declared file formats as Markdown tables (those of docs/formats.md); with --json "
      "as JSON");
  po::variables_map vm;
  if (!ParseCommand(args, options, {{"file", "FILE", "a uavsec HDF5 file"}}, &vm)) return kExitOk;
  if (vm.count("formats")) {
    std::printf("%s", (vm.count("json") ? FormatsJson() : format::FormatsMarkdown()).c_str());
    return kExitOk;
  }
  if (!vm.count("file")) throw InputError("usage: uavsec info FILE [--json | --check]");
  if (vm.count("json") && vm.count("check")) {
    throw InputError("--json and --check: give one of them");
  }
  const std::string path = vm["file"].as<std::string>();
  const std::string shown = text::Printable(path);
  const h5::Object root = h5::OpenFile(path, /*writable=*/false);
  h5::VerifyContents(root);
  if (!h5::HasAttribute(root, "format")) {
    throw FileError("'" + path + "' is an HDF5 file but not a uavsec file (no 'format' attribute)");
  }
  format::RequireKnownFormatVersion(root);  // the tables that describe it are of these versions
  if (vm.count("check")) {
    std::vector<std::string> problems = format::CheckConformance(root);
    if (problems.empty()) CheckContentsOf(root, path);  // as the readers check them
    for (const std::string& p : problems) {
      std::printf("%s: %s\n", shown.c_str(), text::Printable(p).c_str());
    }
    if (!problems.empty()) {
      throw FileError("'" + path + "' does not conform to its declared format (" +
                      std::to_string(problems.size()) +
                      (problems.size() == 1 ? " line" : " lines") + " above)");
    }
    std::printf("%s: conforms to %s\n", shown.c_str(),
                text::Printable(h5::ReadStringAttribute(root, "format")).c_str());
    return kExitOk;
  }
  if (vm.count("json")) {
    JsonWriter w{h5::ReadStringAttribute(root, "format"), {}};
    if (h5::Exists(root, "sweep_keys") && !h5::DescribeChild(root, "sweep_keys").is_group) {
      w.sweep_keys = h5::ReadStringDataset(root, "sweep_keys");
    }
    ordered_json out = ordered_json::object();
    out["file"] = path;
    out["format"] = w.format;
    out.update(w.Group(root, ""));
    std::cout << JsonText(std::move(out), 2) << "\n";
    return kExitOk;
  }
  std::printf("%s\n", shown.c_str());
  PrintAttributes(root, "  ");
  if (!h5::HasAttribute(root, seal::kSealAttribute)) {
    std::printf("  (not sealed: a file of format version %lld carries no %s)\n",
                static_cast<long long>(h5::ReadIntAttribute(root, "format_version")),
                seal::kSealAttribute);
  }
  PrintTree(root, "  ", 0);
  return kExitOk;
}

}  // namespace uavsec::cli
