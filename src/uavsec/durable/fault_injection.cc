#include "uavsec/durable/fault_injection.h"

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <string>

namespace uavsec::durable {

// Fault injection for the durability tests: UAVSEC_FAULT_KILL_AT=<point>:<k> kills the process
// with SIGKILL at <point> ("before-flush": datasets written but not flushed; "before-rename":
// the temporary complete and synced, not yet published) of the k-th commit of this process.
void MaybeInjectFault(const char* point) {
  static std::atomic<int> commits{0};
  static const char* spec = std::getenv("UAVSEC_FAULT_KILL_AT");
  if (!spec) return;
  if (std::string(point) == "before-flush") ++commits;  // every commit passes here first
  const std::string s(spec);
  const auto colon = s.find(':');
  if (colon == std::string::npos || s.substr(0, colon) != point) return;
  if (commits.load() == std::atoi(s.c_str() + colon + 1)) ::raise(SIGKILL);
}

}  // namespace uavsec::durable
