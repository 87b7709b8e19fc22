// Progress of a long command on stderr, for a person or for a log.
#pragma once

#include <cstddef>
#include <functional>

namespace omni::cli {

/// A progress callback (done, total) that draws a bar ("  what [####    ] 12/40") when stderr is
/// a terminal, and otherwise writes one line each time another tenth of the work is done
/// ("what: 4/40 frames (10 %)"), so that the log of a long run shows where it is.
std::function<void(std::size_t, std::size_t)> frame_progress(const char* what);

}  // namespace omni::cli
