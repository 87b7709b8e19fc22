// What every benchmark shares: its command line and its report.
//
//   bench_NAME [--out FILE] [--frames N] [--seed N] [--quick]
//
// The report is one JSON object with stable keys, printed on stdout and, with --out, written
// atomically to FILE (what `make bench` collects in build/<preset>/bench/).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/io/atomic_file.hpp"

namespace omni::bench {

struct Args {
  std::string out_path;                    ///< --out: also write the report here
  std::optional<long> frames;              ///< --frames: how many frames/iterations (> 0)
  std::optional<unsigned long long> seed;  ///< --seed
  bool quick = false;                      ///< --quick: a short run
};

/// Parses the command line; prints what is wrong and exits with status 2 on a bad argument.
inline Args parse_args(const char* name, int argc, char** argv) {
  Args a;
  const auto value = [&](int& i) -> const char* {
    if (i + 1 >= argc) {
      std::fprintf(stderr, "%s: %s needs a value\n", name, argv[i]);
      std::exit(2);
    }
    return argv[++i];
  };
  const auto number = [&](const char* flag, const char* text) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(text, &end, 10);
    if (!*text || *end || text[0] == '-') {
      std::fprintf(stderr, "%s: %s expects a non-negative integer, got \"%s\"\n", name, flag, text);
      std::exit(2);
    }
    return v;
  };
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out")) {
      a.out_path = value(i);
    } else if (!std::strcmp(argv[i], "--frames")) {
      const unsigned long long n = number("--frames", value(i));
      if (n == 0) {
        std::fprintf(stderr, "%s: --frames must be at least 1\n", name);
        std::exit(2);
      }
      a.frames = static_cast<long>(n);
    } else if (!std::strcmp(argv[i], "--seed")) {
      a.seed = number("--seed", value(i));
    } else if (!std::strcmp(argv[i], "--quick")) {
      a.quick = true;
    } else {
      std::fprintf(stderr,
                   "%s: unknown argument \"%s\" (--out FILE, --frames N, --seed N, --quick)\n",
                   name, argv[i]);
      std::exit(2);
    }
  }
  return a;
}

/// Prints the report and writes it to `out_path` (if not empty); returns main's exit status.
inline int emit(const char* name, const nlohmann::json& report, const std::string& out_path) {
  const std::string text = report.dump(2) + "\n";
  std::fputs(text.c_str(), stdout);
  if (out_path.empty()) return 0;
  try {
    io::write_file_atomic(out_path, text);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: cannot write %s: %s\n", name, out_path.c_str(), e.what());
    return 1;
  }
  return 0;
}

}  // namespace omni::bench
