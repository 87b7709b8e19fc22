// Writing files so that nothing is lost: write a temporary file beside the target, flush, fsync,
// rename over the target (atomic on POSIX). A crash leaves either the old file or the new one.
#pragma once

#include <string>

namespace omni::io {

/// Writes `content` to `path` atomically. Throws omni::Error naming the path on failure.
void write_file_atomic(const std::string& path, const std::string& content);

/// Reads a whole file. Throws omni::FormatError(path, "", "cannot open ...") if unreadable.
std::string read_file(const std::string& path);

}  // namespace omni::io
