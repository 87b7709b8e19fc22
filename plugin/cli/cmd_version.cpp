// `omnimeter version`: the software version and the libraries it was built against.
#include <Eigen/Core>
#include <iostream>

#include "plugin/cli/command.hpp"

namespace {
omni::cli::Registrar reg{"version", "Print the version of omnimeter and its libraries",
                         [](CLI::App&) -> omni::cli::RunFn {
                           return [] {
                             std::cout << "omnimeter " << OMNI_VERSION_STRING << " (Eigen "
                                       << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "."
                                       << EIGEN_MINOR_VERSION << ")\n";
                             return 0;
                           };
                         }};
}  // namespace
