// capsim: the command-line front end. Subcommands live in app/*_command.cc and register
// themselves through command_registry.h; this file parses and is the one place that turns a
// failure into its one line on stderr and its exit code:
//   0 ok; 1 the command ran but a run or a bound failed (RunFailure);
//   2 bad input or an environment that cannot take the output (InputError, a command-line parse
//     error, a file-system error such as an output folder that cannot be created);
//   3 a defect of CapSim itself (any other exception): never a user's mistake.
#include <cstdio>
#include <exception>
#include <iostream>

#include <filesystem>

#include "app/command_registry.h"
#include "common/input_error.h"

int main(int argc, char** argv) {
  CLI::App app{"CapSim: magnetically driven tethered capsule simulator"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "capsim 0.1.0");
  for (const auto& registrar : capsim::app::CommandRegistrars()) registrar(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fflush(stdout);
    std::cerr << "capsim: " << capsim::OneLine(e.what()) << "\n";
    return 2;
  } catch (const capsim::InputError& e) {
    std::cerr << "capsim: " << capsim::OneLine(e.what()) << "\n";
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << "capsim: " << capsim::OneLine(e.what()) << "\n";
    return 2;
  } catch (const capsim::app::RunFailure& e) {
    std::cerr << "capsim: " << capsim::OneLine(e.what()) << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "capsim: internal error: " << capsim::OneLine(e.what()) << "\n";
    return 3;
  }
  return 0;
}
