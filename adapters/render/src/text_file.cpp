// SPDX-License-Identifier: Apache-2.0
// text_file.cpp — see text_file.h.
#include "text_file.h"
#include "pnt_fail.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace pntr {

namespace {
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) close(fd);
  }
};
}  // namespace

pnt_status read_regular_file(const std::string &path, uint64_t max_bytes, std::string *data) {
  Fd f{open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (f.fd < 0)
    return pnt_fail(PNT_ERROR_IO, "%s: cannot open: %s", path.c_str(), std::strerror(errno));
  struct stat st;
  if (fstat(f.fd, &st) != 0 || !S_ISREG(st.st_mode))
    return pnt_fail(PNT_ERROR_IO, "%s: not a regular file (a directory, FIFO, device or socket)",
                    path.c_str());
  if (uint64_t(st.st_size) > max_bytes)
    return pnt_fail(PNT_ERROR_TOO_LARGE, "%s: %llu bytes, more than the limit of %llu",
                    path.c_str(), (unsigned long long)st.st_size, (unsigned long long)max_bytes);
  data->assign(size_t(st.st_size), '\0');
  size_t got = 0;
  while (got < data->size()) {
    ssize_t n = read(f.fd, &(*data)[got], data->size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // error, or the file shrank under us
    got += size_t(n);
  }
  if (got != data->size()) return pnt_fail(PNT_ERROR_IO, "%s: read failed", path.c_str());
  return PNT_OK;
}

std::string parent_dir(const std::string &path) {
  size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace pntr
