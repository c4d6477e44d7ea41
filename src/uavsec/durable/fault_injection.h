#ifndef UAVSEC_DURABLE_FAULT_INJECTION_H_
#define UAVSEC_DURABLE_FAULT_INJECTION_H_

// A test hook, never installed: the durability tests kill a process at a named point of its
// publication and check what is left on disk.

namespace uavsec::durable {

// UAVSEC_FAULT_KILL_AT=<point>:<k> kills the process with SIGKILL at <point> of its k-th commit
// ("before-flush": datasets written but not flushed; "before-rename": the temporary complete and
// synced, not yet published).
void MaybeInjectFault(const char* point);

}  // namespace uavsec::durable

#endif  // UAVSEC_DURABLE_FAULT_INJECTION_H_
