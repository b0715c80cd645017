// The per-task traits other layers read (floor style, DCS support and its traits, camera,
// episode, distraction, success, bisimulation factor) and each task's controller, pinned for
// every registered task.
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
    EXPECT_EQ(task->traits().white_floor_domain, want.white_floor);
    EXPECT_EQ(task->traits().default_camera, want.camera);
    const auto dcs = task->traits().dcs;
    ASSERT_EQ(dcs.has_value(), want.dcs);
    if (!dcs) continue;
    EXPECT_EQ(dcs->floor_alpha, want.floor_alpha);
    EXPECT_EQ(dcs->camera_upper_quadrant, want.upper_quadrant);
  }
}

TEST(TaskTraits, EpisodeDistractionSuccessAndBisimulationTraits) {
  // maniskill-tasks.md §1: 100 control steps at repeat 1, rewards mapped onto [0, 2]; DMC: the defaults.
  const std::map<std::string, double> manip_bisim_scale{{"lift_cube", 2.0 / 6.5}, {"turn_faucet", 0.2}};
  for (const std::string& name : task_names()) {
    SCOPED_TRACE(name);
    const TaskTraits t = make_task(name)->traits();
    const bool manip = manip_bisim_scale.count(name) > 0;
    EXPECT_EQ(t.time_limit_steps, manip ? 100 : 1000);
    EXPECT_EQ(t.default_action_repeat, manip ? 1 : 0);
    EXPECT_EQ(t.default_distraction, manip ? "images" : "none");
    EXPECT_EQ(t.has_success, manip);
    EXPECT_DOUBLE_EQ(t.bisim_reward_scale, manip ? manip_bisim_scale.at(name) : 1.0);
  }
}

TEST(TaskTraits, DmcTasksUseTheDmcControllerAndManipulationTasksTheirOwn) {
  EnvConfig cfg;
  cfg.render = false;
  for (const std::string& name : task_names()) {
    SCOPED_TRACE(name);
    const Env e(make_task(name), cfg, 0);
    const bool manip = name == "lift_cube" || name == "turn_faucet";
    const bool dmc_controller = dynamic_cast<const DmcController*>(&e.controller()) != nullptr;
    EXPECT_EQ(dmc_controller, !manip);
    EXPECT_EQ(e.action_dim(), manip ? 7 : e.physics().m->nu);  // pd_ee_delta_pose: 7; DMC: one per actuator
    float a[7];
    EXPECT_EQ(e.controller().scripted_action(e.physics(), 0, a), manip);
  }
}

TEST(TaskTraits, EnvCameraMinusOneIsTheTasksOwn) {
  EnvConfig cfg;
  cfg.render = false;
  ASSERT_EQ(cfg.camera, -1);
  const Env own(make_task("walker_walk"), cfg, 0);
  EXPECT_EQ(own.config().camera, make_task("walker_walk")->traits().default_camera);
  cfg.camera = 1;
  const Env chosen(make_task("walker_walk"), cfg, 0);
  EXPECT_EQ(chosen.config().camera, 1);
}

}  // namespace
}  // namespace hrssm::env
