#pragma once
// The `kinect3d` CLI: one executable, one boost::program_options parser style, one file per
// subcommand. Each subcommand file registers itself with KINECT3D_COMMAND so adding one touches
// no shared file.
#include <functional>
#include <string>
#include <vector>

#include <boost/program_options.hpp>

namespace kinect3d::cli {

namespace po = boost::program_options;

struct Command {
  std::string name;
  std::string summary;
  /// Runs the subcommand on its own arguments (argv[0] is the subcommand name). Returns the exit code.
  std::function<int(int argc, char** argv)> run;
};

std::vector<Command>& commands();

struct CommandRegistrar {
  CommandRegistrar(const std::string& name, const std::string& summary, std::function<int(int, char**)> run) {
    commands().push_back({name, summary, std::move(run)});
  }
};

/// Parses a subcommand's options (with --help), positionals in order. Returns false when --help was
/// printed; throws po::error on bad options (main prints it with the subcommand's usage).
bool parseOptions(int argc, char** argv, const std::string& usage, const po::options_description& options,
                  const po::positional_options_description& positionals, po::variables_map* vm);

}  // namespace kinect3d::cli

#define KINECT3D_COMMAND_CONCAT2(a, b) a##b
#define KINECT3D_COMMAND_CONCAT(a, b) KINECT3D_COMMAND_CONCAT2(a, b)
/// Registers a subcommand: KINECT3D_COMMAND("info", "print what a dataset holds", runInfo);
#define KINECT3D_COMMAND(name, summary, fn) \
  static ::kinect3d::cli::CommandRegistrar KINECT3D_COMMAND_CONCAT(kinect3d_command_, __LINE__)(name, summary, fn)
