#include <algorithm>
#include <map>

#include "common/error.h"
#include "env/task.h"

namespace hrssm::env {

TaskTraits dmc_traits(std::optional<DcsTraits> dcs, bool white_floor_domain) {
  TaskTraits t;
  t.dcs = dcs;
  t.white_floor_domain = white_floor_domain;
  return t;
}

Controller& Task::controller() {
  static DmcController dmc;  // stateless: one for every DMC task
  return dmc;
}

static std::map<std::string, TaskFactory>& registry() {
  static std::map<std::string, TaskFactory> r;
  return r;
}

TaskRegistration::TaskRegistration(const char* name, TaskFactory factory) { registry()[name] = factory; }

// Task files register themselves from static initialisers; those objects live in a static
// library, so each task file src/env/tasks/<domain>.cpp also defines link_task_<domain>(),
// and CMake passes the list of those files as HRSSM_TASK_LIST = X(walker)X(cheetah)...
#ifndef HRSSM_TASK_LIST
#define HRSSM_TASK_LIST
#endif
#define X(dom) void link_task_##dom();
HRSSM_TASK_LIST
#undef X

static void link_all_tasks() {
#define X(dom) link_task_##dom();
  HRSSM_TASK_LIST
#undef X
}

std::vector<std::string> task_names() {
  link_all_tasks();
  std::vector<std::string> names;
  for (const auto& [name, f] : registry()) names.push_back(name);
  return names;
}

std::string canonical_task_name(const std::string& raw) {
  link_all_tasks();
  std::string name = raw;
  if (name.rfind("dmc_", 0) == 0) name = name.substr(4);
  if (name.rfind("rms_", 0) == 0) name = name.substr(4);  // the reference's rms_lift_cube, rms_turn_faucet
  if (name.rfind("cup_", 0) == 0) name = "ball_in_cup_" + name.substr(4);
  if (registry().count(name)) return name;
  std::string known;
  for (const auto& [n, f] : registry()) known += (known.empty() ? "" : ", ") + n;
  throw UsageError("unknown task '" + raw + "'; known tasks: " + known);
}

std::unique_ptr<Task> make_task(const std::string& name) {
  return registry().at(canonical_task_name(name))();
}

}  // namespace hrssm::env
