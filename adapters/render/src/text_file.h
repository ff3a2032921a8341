/* SPDX-License-Identifier: Apache-2.0 */
// text_file.h — reading a whole input file (scene, Include, spectrum) with
// the guards every user-named path needs: opened without blocking, refused
// unless it is a regular file (a directory, FIFO, device such as /dev/zero
// or socket is an error, never a hang), and refused above a size limit
// before anything is read.
#ifndef PNT_RENDER_TEXT_FILE_H
#define PNT_RENDER_TEXT_FILE_H

#include <pnt/pnt_common.h>

#include <cstdint>
#include <string>

namespace pntr {

// Reads `path` into *data. IO with "path: reason" in pnt_last_error_message()
// when it cannot be opened, is not a regular file or a read fails;
// TOO_LARGE when it is larger than max_bytes.
pnt_status read_regular_file(const std::string &path, uint64_t max_bytes, std::string *data);

// The directory part of a path ("." when it has none).
std::string parent_dir(const std::string &path);

}  // namespace pntr

#endif
