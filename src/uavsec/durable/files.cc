#include "uavsec/durable/files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>

#include "uavsec/error.h"

namespace uavsec::durable {
namespace {

namespace fs = std::filesystem;

void WriteAllTo(int fd, const char* data, size_t size, const std::string& shown_as) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      throw FileError("cannot write '" + shown_as + "': " + SystemReason(error));
    }
    data += n, size -= static_cast<size_t>(n);
  }
}

void CloseChecked(int fd, const std::string& shown_as) {
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    throw FileError("cannot write '" + shown_as + "' (fsync): " + SystemReason(error));
  }
  if (::close(fd) != 0) {
    throw FileError("cannot write '" + shown_as + "' (close): " + SystemReason(errno));
  }
}

std::uint64_t Fnv1a(std::uint64_t h, const char* data, size_t size) {
  for (size_t i = 0; i < size; ++i) {
    h = (h ^ static_cast<unsigned char>(data[i])) * 1099511628211ull;
  }
  return h;
}

constexpr std::uint64_t kFnvBasis = 14695981039346656037ull;

FileIdentity IdentityOfOpen(int fd) {
  struct stat st = {};
  ::fstat(fd, &st);
  FileIdentity id;
  id.device = st.st_dev;
  id.inode = st.st_ino;
  id.size = static_cast<std::uint64_t>(st.st_size);
  id.mtime_ns = static_cast<std::uint64_t>(st.st_mtim.tv_sec) * 1'000'000'000ull +
                static_cast<std::uint64_t>(st.st_mtim.tv_nsec);
  return id;
}

fs::path Resolved(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) p = fs::absolute(path, ec).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // a trailing separator
  return p;
}

bool IsWithin(const fs::path& inner, const fs::path& outer) {
  return std::mismatch(outer.begin(), outer.end(), inner.begin(), inner.end()).first == outer.end();
}

}  // namespace

void WriteTextFileAtomically(const std::string& path, const std::string& text) {
  TempPath temp(path);
  const int fd = temp.OpenExclusive();
  WriteAllTo(fd, text.data(), text.size(), path);
  CloseChecked(fd, path);
  temp.Publish();
}

std::string ReadTextFile(const std::string& path, const std::string& what,
                         std::uint64_t max_bytes) {
  struct stat st = {};
  if (::stat(path.c_str(), &st) != 0) {
    throw FileError("cannot read " + what + " '" + path + "': " + SystemReason(errno));
  }
  if (!S_ISREG(st.st_mode)) {
    throw FileError("cannot read " + what + " '" + path + "': not a regular file");
  }
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes) {
    throw FileError("cannot read " + what + " '" + path + "': " + std::to_string(st.st_size) +
                    " bytes, more than the " + std::to_string(max_bytes) + " such a file may have");
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw FileError("cannot read " + what + " '" + path + "': " + SystemReason(errno));
  std::string text;
  char buffer[1 << 14];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      throw FileError("cannot read " + what + " '" + path + "': " + SystemReason(error));
    }
    if (n == 0) break;
    text.append(buffer, static_cast<size_t>(n));
    if (text.size() > max_bytes) {  // it grew while being read
      ::close(fd);
      throw FileError("cannot read " + what + " '" + path + "': more than " +
                      std::to_string(max_bytes) + " bytes");
    }
  }
  ::close(fd);
  return text;
}

bool WriteTextFileIfAbsent(const std::string& path, const std::string& text) {
  TempPath temp(path);
  const int fd = temp.OpenExclusive();
  WriteAllTo(fd, text.data(), text.size(), path);
  CloseChecked(fd, path);
  return temp.PublishIfAbsent();
}

FileIdentity CopyFileContents(const std::string& source, TempPath& temp) {
  const int in = ::open(source.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) {
    throw FileError(errno == ENOENT ? "no such file '" + source + "'"
                                    : "cannot read '" + source + "': " + SystemReason(errno));
  }
  FileIdentity id = IdentityOfOpen(in);
  int out = -1;
  try {
    out = temp.OpenExclusive();
  } catch (...) {
    ::close(in);
    throw;
  }
  std::uint64_t hash = kFnvBasis;
  std::vector<char> buffer(1 << 16);
  for (;;) {
    const ssize_t n = ::read(in, buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(in), ::close(out);
      throw FileError("cannot read '" + source + "': " + SystemReason(error));
    }
    if (n == 0) break;
    hash = Fnv1a(hash, buffer.data(), static_cast<size_t>(n));
    try {
      WriteAllTo(out, buffer.data(), static_cast<size_t>(n), source);
    } catch (...) {
      ::close(in);
      throw;
    }
  }
  ::close(in);
  CloseChecked(out, source);
  id.content_hash = hash;
  return id;
}

FileIdentity IdentityOf(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return {};
  FileIdentity id = IdentityOfOpen(fd);
  std::uint64_t hash = kFnvBasis;
  std::vector<char> buffer(1 << 16);
  for (ssize_t n; (n = ::read(fd, buffer.data(), buffer.size())) > 0;) {
    hash = Fnv1a(hash, buffer.data(), static_cast<size_t>(n));
  }
  ::close(fd);
  id.content_hash = hash;
  return id;
}

void CheckOutputOutsideInputs(const std::string& option, const std::string& out,
                              const std::vector<std::string>& inputs) {
  const fs::path target = Resolved(out);
  for (const std::string& input : inputs) {
    const fs::path source = Resolved(input);
    if (IsWithin(target, source)) {
      throw InputError(option + " '" + out + "' " + (target == source ? "is" : "lies inside") +
                       " the input '" + input + "' and would overwrite it: write elsewhere");
    }
  }
}

}  // namespace uavsec::durable
