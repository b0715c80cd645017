// hrssm: world-model reinforcement learning from pixels under visual distractions.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "cli/command.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/process_tuning.h"
#include "hrssm/version.h"

namespace {

// CLI11 reports an unknown first word only as "A subcommand is required"; name it instead.
bool is_unknown_command(int argc, char** argv, const std::map<std::string, std::function<int()>>& runners) {
  return argc > 1 && argv[1][0] != '-' && !runners.count(argv[1]);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hrssm::cli;
  hrssm::tune_allocator();  // before any large allocation
  CLI::App app{"hrssm: HRSSM and DreamerV3 world-model agents from pixels, with visual distractions"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hrssm " HRSSM_VERSION_STRING);
  std::map<std::string, std::function<int()>> runners;
  for (auto& cmd : registered_commands()) {
    CLI::App* sub = app.add_subcommand(cmd.name, cmd.description);
    runners[cmd.name] = cmd.setup(*sub);
  }
  if (is_unknown_command(argc, argv, runners)) {
    std::string known;
    for (const auto& [name, run] : runners) known += (known.empty() ? "" : ", ") + name;
    std::fprintf(stderr, "error: unknown command '%s'; commands: %s\n", argv[1], known.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    // CLI11 returns 0 for --help/--version; every real parse error is a usage error (2).
    return code == 0 ? 0 : 2;
  } catch (const hrssm::UsageError& e) {  // a flag value its converter refused
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  try {
    for (auto* sub : app.get_subcommands()) return runners.at(sub->get_name())();
  } catch (const hrssm::UsageError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const hrssm::IoError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return hrssm::kIoErrorExitCode;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the user gave that cannot be made or written (no such parent, not a folder, no
    // permission), or the system failing (disk full): the message names the path either way.
    std::fprintf(stderr, "error: %s\n", e.what());
    return hrssm::is_io_failure(e.code().value()) ? hrssm::kIoErrorExitCode : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
