// `hrssm tasks`: one task name per line.
#include <cstdio>

#include "cli/command.h"
#include "env/task.h"

namespace hrssm::cli {
namespace {

CommandRegistration reg("tasks", "List the built-in tasks, one per line", [](CLI::App& sub) {
  return [] {
    for (const auto& name : env::task_names()) std::printf("%s\n", name.c_str());
    return 0;
  };
});

}  // namespace
}  // namespace hrssm::cli
