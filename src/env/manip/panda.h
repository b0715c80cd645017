// The Franka Panda arm of the manipulation tasks (lift_cube, turn_faucet), written by us from the
// kinematics, inertias and finger boxes of the ManiSkill2 task notes (maniskill-tasks.md §2).
//
// Our approximations (docs/tasks.md "Manipulation tasks"): the arm links are capsules/boxes sized from
// the collision-mesh bounding boxes of §2.4 (the reference uses one convex mesh per link); the
// fingers are the spec's exact 4 boxes each; the robot does not collide with itself (the
// reference disables 37 of its link pairs, and the capsules would overlap at the joints).
#pragma once

#include <array>
#include <cmath>
#include <string>

namespace hrssm::env::manip {

// §2.2: base (panda_link0) pose of both tasks (identity rotation).
constexpr std::array<double, 3> kPandaBasePos{-0.615, 0.0, 0.05};
// §2.2: reset joint configurations [j1..j7, finger1, finger2].
constexpr std::array<double, 9> kQposLow{0.0, M_PI / 4, 0.0, -5 * M_PI / 8, 0.0, 7 * M_PI / 8, M_PI / 4, 0.04, 0.04};
constexpr std::array<double, 9> kQposHigh{0.0, M_PI / 8, 0.0, -5 * M_PI / 8, 0.0, 3 * M_PI / 4, M_PI / 4, 0.04, 0.04};

// Names in the compiled model.
constexpr int kArmJoints = 7;
constexpr int kRobotJoints = 9;
extern const char* const kPandaJointNames[kRobotJoints];  // panda_joint1..7, panda_finger_joint1/2
constexpr const char* kTcpSite = "panda_hand_tcp";         // §2.1: the end effector and `tcp`
constexpr const char* kLeftFingerBody = "panda_leftfinger";
constexpr const char* kRightFingerBody = "panda_rightfinger";

// Contact bits (MuJoCo collides a pair when contype & conaffinity of either side match): the
// robot touches objects and the ground but never itself.
constexpr int kRobotContype = 2, kRobotConaffinity = 1;
constexpr int kObjectContype = 1, kObjectConaffinity = 3;

// Materials the Panda uses (appended after common_assets_xml's).
std::string panda_materials_xml();
// The robot's <default> classes "panda" and "finger" (to go inside the model's <default>).
std::string panda_defaults_xml();
// The <body> tree of the robot (to go into <worldbody>), the <actuator> block (9 position
// actuators, §3.3) and the <contact> excludes.
std::string panda_body_xml();
std::string panda_actuator_xml();

}  // namespace hrssm::env::manip
