// Subcommands of the `hrssm` program register themselves here (one file per command).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace hrssm::cli {

// setup() adds the subcommand's options to `sub` and returns the function that runs it
// (returning the process exit code). Options must be bound to state the closure owns.
using CommandSetup = std::function<std::function<int()>(CLI::App& sub)>;

struct CommandRegistration {
  CommandRegistration(const char* name, const char* description, CommandSetup setup);
};

struct RegisteredCommand {
  std::string name, description;
  CommandSetup setup;
};
std::vector<RegisteredCommand>& registered_commands();

// Options every command that builds environments shares (--gl).
void add_gl_option(CLI::App& sub, std::string& gl);
void apply_gl_option(const std::string& gl);

}  // namespace hrssm::cli
