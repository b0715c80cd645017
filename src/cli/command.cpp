#include "cli/command.h"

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
