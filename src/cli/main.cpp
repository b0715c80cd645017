// hrssm: world-model reinforcement learning from pixels under visual distractions.
#include <cstdio>
#include <exception>
#include <map>
#include <memory>

#include "cli/command.h"
#include "common/error.h"
#include "common/process_tuning.h"
#include "render/renderer.h"

namespace hrssm::cli {

std::vector<RegisteredCommand>& registered_commands() {
  static std::vector<RegisteredCommand> commands;
  return commands;
}

CommandRegistration::CommandRegistration(const char* name, const char* description, CommandSetup setup) {
  registered_commands().push_back({name, description, std::move(setup)});
}

void add_gl_option(CLI::App& sub, std::string& gl) {
  sub.add_option("--gl", gl, "OpenGL backend for offscreen rendering: auto (EGL on a GPU, else OSMesa), osmesa, egl")
      ->check(CLI::IsMember({"auto", "osmesa", "egl"}))
      ->capture_default_str();
}

void apply_gl_option(const std::string& gl) { render::set_default_backend(render::parse_backend(gl)); }

}  // namespace hrssm::cli

int main(int argc, char** argv) {
  using namespace hrssm::cli;
  hrssm::tune_allocator();  // before any large allocation
  CLI::App app{"hrssm: HRSSM and DreamerV3 world-model agents from pixels, with visual distractions"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hrssm 0.1.0");
  std::map<std::string, std::function<int()>> runners;
  for (auto& cmd : registered_commands()) {
    CLI::App* sub = app.add_subcommand(cmd.name, cmd.description);
    runners[cmd.name] = cmd.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    // CLI11 returns 0 for --help/--version; every real parse error is a usage error (2).
    return code == 0 ? 0 : 2;
  }
  try {
    for (auto* sub : app.get_subcommands()) return runners.at(sub->get_name())();
  } catch (const hrssm::UsageError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
