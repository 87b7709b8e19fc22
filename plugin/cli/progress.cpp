#include "plugin/cli/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <string>

namespace omni::cli {

std::function<void(std::size_t, std::size_t)> frame_progress(const char* what) {
  if (::isatty(STDERR_FILENO)) {
    return [what](std::size_t done, std::size_t total) {
      const int width = 40;
      const int filled = total ? static_cast<int>(width * done / total) : width;
      std::fprintf(stderr, "\r  %s [%-*s] %zu/%zu", what, width,
                   std::string(static_cast<std::size_t>(filled), '#').c_str(), done, total);
      if (done == total) std::fprintf(stderr, "\n");
      std::fflush(stderr);
    };
  }
  return [what](std::size_t done, std::size_t total) {
    if (total == 0 || done == 0 || done * 10 / total == (done - 1) * 10 / total) return;
    std::fprintf(stderr, "%s: %zu/%zu frames (%zu %%)\n", what, done, total, done * 100 / total);
    std::fflush(stderr);
  };
}

}  // namespace omni::cli
