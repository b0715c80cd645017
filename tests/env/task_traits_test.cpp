// The per-task traits other layers read (floor style, DCS support and its traits, camera),
// pinned for every registered task.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "env/env.h"
#include "env/task.h"

namespace hrssm::env {
namespace {

struct ExpectedTraits {
  std::string domain;
  bool white_floor;
  bool dcs;               // the DCS port supports the domain
  double floor_alpha;     // DcsTraits::floor_alpha (when dcs)
  bool upper_quadrant;    // DcsTraits::camera_upper_quadrant (when dcs)
  int camera;
};

const std::map<std::string, ExpectedTraits>& expected_traits() {
  static const std::map<std::string, ExpectedTraits> table{
      {"ball_in_cup_catch", {"ball_in_cup", false, true, 0.3, true, 0}},
      {"cartpole_balance", {"cartpole", false, true, 0.3, true, 0}},
      {"cartpole_swingup", {"cartpole", false, true, 0.3, true, 0}},
      {"cheetah_run", {"cheetah", true, true, 1.0, true, 0}},
      {"finger_spin", {"finger", false, true, 0.3, true, 0}},
      {"hopper_hop", {"hopper", true, false, 0, false, 0}},
      {"lift_cube", {"lift_cube", false, true, 0.0, true, 0}},
      {"turn_faucet", {"turn_faucet", false, true, 0.0, true, 0}},
      {"hopper_stand", {"hopper", true, false, 0, false, 0}},
      {"pendulum_swingup", {"pendulum", false, false, 0, false, 0}},
      {"reacher_easy", {"reacher", false, true, 0.0, false, 0}},
      {"walker_run", {"walker", true, true, 1.0, true, 0}},
      {"walker_stand", {"walker", true, true, 1.0, true, 0}},
      {"walker_walk", {"walker", true, true, 1.0, true, 0}},
  };
  return table;
}

TEST(TaskTraits, EveryRegisteredTaskIsPinned) {
  for (const std::string& name : task_names()) EXPECT_EQ(expected_traits().count(name), 1u) << name;
  EXPECT_EQ(task_names().size(), expected_traits().size());
}

TEST(TaskTraits, EachTaskHasItsDomainFloorDcsAndCameraTraits) {
  for (const auto& [name, want] : expected_traits()) {
    SCOPED_TRACE(name);
    const auto task = make_task(name);
    EXPECT_EQ(task->domain(), want.domain);
    EXPECT_EQ(task->white_floor_domain(), want.white_floor);
    EXPECT_EQ(task->default_camera(), want.camera);
    const auto dcs = task->dcs_traits();
    ASSERT_EQ(dcs.has_value(), want.dcs);
    if (!dcs) continue;
    EXPECT_EQ(dcs->floor_alpha, want.floor_alpha);
    EXPECT_EQ(dcs->camera_upper_quadrant, want.upper_quadrant);
  }
}

TEST(TaskTraits, EnvCameraMinusOneIsTheTasksOwn) {
  EnvConfig cfg;
  cfg.render = false;
  ASSERT_EQ(cfg.camera, -1);
  const Env own(make_task("walker_walk"), cfg, 0);
  EXPECT_EQ(own.config().camera, make_task("walker_walk")->default_camera());
  cfg.camera = 1;
  const Env chosen(make_task("walker_walk"), cfg, 0);
  EXPECT_EQ(chosen.config().camera, 1);
}

}  // namespace
}  // namespace hrssm::env
