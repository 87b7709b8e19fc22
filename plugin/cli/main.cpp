// omnimeter: the command-line face. Each sub-command is registered from its own cmd_*.cpp file.
#include <algorithm>
#include <iostream>
#include <map>

#include "core/common/error.hpp"
#include "plugin/cli/command.hpp"

namespace omni::cli {
std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}
}  // namespace omni::cli

int main(int argc, char** argv) {
  using namespace omni::cli;
  CLI::App app{"omnimeter: one camera on a two-axis stage as a 3D point-measuring instrument"};
  app.require_subcommand(1);
  app.set_version_flag("--version", OMNI_VERSION_STRING);
  auto commands = registry();
  std::sort(commands.begin(), commands.end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
  std::map<CLI::App*, RunFn> runs;
  for (const Command& c : commands) {
    CLI::App* sub = app.add_subcommand(c.name, c.description);
    runs[sub] = c.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto& [sub, run] : runs) {
      if (sub->parsed()) return run();
    }
  } catch (const omni::InvalidArgument& e) {
    std::cerr << "omnimeter: error: " << e.what() << "\n";
    return 2;
  } catch (const omni::FormatError& e) {
    std::cerr << "omnimeter: error: " << e.what() << "\n";
    return 2;
  } catch (const omni::TimeoutError& e) {
    std::cerr << "omnimeter: timeout: " << e.what() << "\n";
    return 3;
  } catch (const omni::DeviceError& e) {
    std::cerr << "omnimeter: device error: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "omnimeter: error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
