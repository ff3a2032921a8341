// SPDX-License-Identifier: Apache-2.0
// text_file.cpp — see text_file.h.
#include "text_file.h"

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

bool read_regular_file(const std::string &path, uint64_t max_bytes, std::string *data,
                       std::string *err) {
  Fd f{open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (f.fd < 0) {
    *err = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  struct stat st;
  if (fstat(f.fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    *err = path + ": not a regular file (a directory, FIFO, device or socket)";
    return false;
  }
  if (uint64_t(st.st_size) > max_bytes) {
    *err = path + ": " + std::to_string(uint64_t(st.st_size)) + " bytes, more than the limit of " +
           std::to_string(max_bytes);
    return false;
  }
  data->assign(size_t(st.st_size), '\0');
  size_t got = 0;
  while (got < data->size()) {
    ssize_t n = read(f.fd, &(*data)[got], data->size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // error, or the file shrank under us
    got += size_t(n);
  }
  if (got != data->size()) {
    *err = path + ": read failed";
    return false;
  }
  return true;
}

std::string parent_dir(const std::string &path) {
  size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace pntr
