#ifndef UAVSEC_H5_LIBRARY_H_
#define UAVSEC_H5_LIBRARY_H_

// The HDF5 library's process-wide state, for front ends: whether it may be called from several
// threads, and an exit that skips its shutdown after a failed close.

namespace uavsec::h5 {

// True when libhdf5 was built thread-safe (H5is_library_threadsafe).
bool LibraryIsThreadSafe();

// Ends the process with `status`. After a failed file close libhdf5's own shutdown can crash, so
// it is skipped, and so are the at-exit handlers (leak checkers would report the library state
// that shutdown frees); otherwise the process exits normally.
[[noreturn]] void Exit(int status);

}  // namespace uavsec::h5

#endif  // UAVSEC_H5_LIBRARY_H_
