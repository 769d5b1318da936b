// kinect3d: the command-line front end over the stage libraries (no ROS master needed).
#include <algorithm>
#include <iostream>

#include "cli/command.h"
#include "kinect3d_capture/error.h"

namespace kinect3d::cli {

std::vector<Command>& commands() {
  static std::vector<Command> registry;
  return registry;
}

bool parseOptions(int argc, char** argv, const std::string& usage, const po::options_description& options,
                  const po::positional_options_description& positionals, po::variables_map* vm) {
  po::options_description all(options);
  all.add_options()("help,h", "show this help");
  po::store(po::command_line_parser(argc, argv)  // skips argv[0], the subcommand name
               .options(all).positional(positionals).run(), *vm);
  if (vm->count("help")) {
    std::cout << "usage: kinect3d " << usage << "\n\n" << all << "\n";
    return false;
  }
  po::notify(*vm);
  return true;
}

}  // namespace kinect3d::cli

namespace {

void printUsage() {
  auto cmds = kinect3d::cli::commands();
  std::sort(cmds.begin(), cmds.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::cout << "usage: kinect3d <command> [options]   (kinect3d <command> --help for its options)\n\ncommands:\n";
  for (const auto& c : cmds) std::cout << "  " << c.name << std::string(18 - std::min<size_t>(17, c.name.size()), ' ') << c.summary << "\n";
  std::cout << std::flush;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h" || std::string(argv[1]) == "help") {
    printUsage();
    return argc < 2 ? 1 : 0;
  }
  const std::string name = argv[1];
  for (const auto& c : kinect3d::cli::commands()) {
    if (c.name != name) continue;
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const boost::program_options::error& e) {
      std::cerr << "kinect3d " << name << ": " << e.what() << " (see kinect3d " << name << " --help)\n";
      return 2;
    } catch (const kinect3d::InputError& e) {
      std::cerr << "kinect3d " << name << ": error: " << e.what() << "\n";
      return 1;
    } catch (const std::exception& e) {
      std::cerr << "kinect3d " << name << ": unexpected error: " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "kinect3d: unknown command '" << name << "'\n";
  printUsage();
  return 2;
}
