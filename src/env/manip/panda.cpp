#include "env/manip/panda.h"

#include <iterator>

#include <fmt/format.h>

namespace hrssm::env::manip {

const char* const kPandaJointNames[kRobotJoints] = {
    "panda_joint1", "panda_joint2", "panda_joint3", "panda_joint4",        "panda_joint5",
    "panda_joint6", "panda_joint7", "panda_finger_joint1", "panda_finger_joint2"};

std::string panda_materials_xml() {
  // §2.5 / §8.5: the reference renders the Franka meshes (white links, dark joints and hand).
  return R"(
  <asset>
    <material name="panda_white" rgba=".92 .92 .92 1" specular=".9" shininess=".7"/>
    <material name="panda_dark" rgba=".22 .22 .24 1" specular=".9" shininess=".7"/>
  </asset>
)";
}

std::string panda_defaults_xml() {
  return fmt::format(R"(
    <default class="panda">
      <joint type="hinge" axis="0 0 1" limited="true" damping="100" frictionloss="0"/>
      <geom contype="{ct}" conaffinity="{ca}" friction="1 0.005 0.0001"/>
      <default class="finger">
        <geom type="box" friction="1.5 0.005 0.0001" condim="4" material="panda_dark"/>
      </default>
    </default>
)",
                     fmt::arg("ct", kRobotContype), fmt::arg("ca", kRobotConaffinity));
}

namespace {

// One finger: a stiff joint limit (MuJoCo's default soft limit lets the 10 N close-fully squeeze
// of §3.3 push a 15 g finger 6 mm past 0), and the 4 collision boxes of §2.4 (half extents; `s` = +1 left, -1 right mirrors y
// and the roll of the slanted box). Friction 1.5 = PhysX's average of the pads' 2.0 and the
// cube's 1.0 (MuJoCo takes the max of the pair, §2.5); condim 4 stands in for patch friction.
std::string finger_xml(const char* name, const char* joint, double s) {
  return fmt::format(R"(
          <body name="{name}" pos="0 0 0.0584">
            <inertial pos="0 0 0" mass="0.015" diaginertia="2.375e-06 2.375e-06 7.5e-07"/>
            <joint name="{joint}" type="slide" axis="0 {s} 0" range="0 0.04" damping="100"
                   solreflimit="0.004 1" solimplimit="0.95 0.99 0.001"/>
            <geom class="finger" pos="0 {y1} 0.011" size="0.011 0.0075 0.010"/>
            <geom class="finger" pos="0 {y2} 0.0022" size="0.011 0.0044 0.0019"/>
            <geom class="finger" pos="0 {y3} 0.02835" euler="{roll} 0 0" size="0.00875 0.0035 0.01175"/>
            <geom class="finger" pos="0 {y4} 0.04525" size="0.00875 0.0076 0.00925"/>
          </body>)",
                     fmt::arg("name", name), fmt::arg("joint", joint), fmt::arg("s", s),
                     fmt::arg("y1", s * 0.0185), fmt::arg("y2", s * 0.0068), fmt::arg("y3", s * 0.0159),
                     fmt::arg("roll", s * 0.5235988), fmt::arg("y4", s * 0.00758));
}

}  // namespace

namespace {

// One arm link of §2.1 (child frame in its parent's, quats derived there; joint about local z)
// with its §2.3 inertial (fullinertia = Ixx Iyy Izz Ixy Ixz Iyz) and shapes sized from the §2.4
// mesh bounding boxes. Joint damping 100 (§3.3) comes from the "panda" class.
struct Link {
  const char* name;
  const char* pos;
  const char* quat;
  const char* com;
  double mass;
  const char* inertia;
  const char* joint;  // nullptr for the fixed base
  const char* range;
  const char* geoms;
};

constexpr const char* kQ1 = "1 0 0 0";
constexpr const char* kQm = "0.70710678 -0.70710678 0 0";  // rpy (-pi/2, 0, 0)
constexpr const char* kQp = "0.70710678 0.70710678 0 0";   // rpy (+pi/2, 0, 0)

const Link kLinks[] = {
    {"panda_link0", "", kQ1, "-0.041018 -0.00014 0.049974", 0.629769,
     "0.00315 0.00388 0.004285 8.2904e-07 0.00015 8.2299e-06", nullptr, "",
     R"(<geom type="box" pos="-0.041 0 0.07" size="0.11 0.095 0.07" material="panda_white"/>)"},
    {"panda_link1", "0 0 0.333", kQ1, "0.003875 0.002081 -0.04762", 4.970684,
     "0.70337 0.70661 0.009117 -0.000139 0.006772 0.019169", "panda_joint1", "-2.8973 2.8973",
     R"(<geom type="capsule" fromto="0 0 -0.14 0 0 -0.02" size="0.055" material="panda_white"/>
        <geom type="capsule" fromto="0 0 0 0 -0.075 0" size="0.055" material="panda_white"/>)"},
    {"panda_link2", "0 0 0", kQm, "-0.003141 -0.02872 0.003495", 0.646926,
     "0.007962 0.02811 0.025995 -0.003925 0.010254 0.000704", "panda_joint2", "-1.7628 1.7628",
     R"(<geom type="capsule" fromto="0 0 -0.03 0 0 0.075" size="0.055" material="panda_dark"/>
        <geom type="capsule" fromto="0 0 0 0 -0.14 0" size="0.055" material="panda_white"/>)"},
    {"panda_link3", "0 -0.316 0", kQp, "0.027518 0.039252 -0.066502", 3.228604,
     "0.037242 0.036155 0.01083 -0.004761 -0.011396 -0.012805", "panda_joint3", "-2.8973 2.8973",
     R"(<geom type="capsule" fromto="0 0 -0.066 0 0 -0.01" size="0.055" material="panda_white"/>
        <geom type="capsule" fromto="0.0825 0 0 0.0825 0.056 0" size="0.055" material="panda_dark"/>)"},
    {"panda_link4", "0.0825 0 0", kQp, "-0.05317 0.104419 0.027454", 3.587895,
     "0.025853 0.019552 0.028323 0.007796 -0.001332 0.008641", "panda_joint4", "-3.0718 -0.0698",
     R"(<geom type="capsule" fromto="-0.0825 0 0 -0.0825 0.07 0" size="0.055" material="panda_white"/>)"},
    {"panda_link5", "-0.0825 0.384 0", kQm, "-0.011953 0.041065 -0.038437", 1.225946,
     "0.035549 0.029474 0.008627 -0.002117 -0.004037 0.000229", "panda_joint5", "-2.8973 2.8973",
     R"(<geom type="capsule" fromto="0 0 -0.21 0 0 -0.02" size="0.05" material="panda_white"/>
        <geom type="capsule" fromto="0 0.075 -0.21 0 0.075 -0.14" size="0.04" material="panda_white"/>)"},
    {"panda_link6", "0 0 0", kQp, "0.060149 -0.014117 -0.010517", 1.666555,
     "0.001964 0.004354 0.005433 0.000109 -0.001158 0.000341", "panda_joint6", "-0.0175 3.7525",
     R"(<geom type="capsule" fromto="0 0 -0.03 0 0 0.03" size="0.045" material="panda_dark"/>
        <geom type="capsule" fromto="0.02 0 0 0.088 0 0" size="0.04" material="panda_white"/>)"},
    {"panda_link7", "0.088 0 0", kQp, "0.010517 -0.004252 0.061597", 0.735522,
     "0.012516 0.010027 0.004815 -0.000428 -0.001196 -0.000741", "panda_joint7", "-2.8973 2.8973",
     R"(<geom type="cylinder" pos="0 0 0.08" size="0.044 0.027" material="panda_dark"/>)"},
};

std::string link_open_xml(const Link& l, const std::string& pos) {
  std::string xml = fmt::format(R"(
    <body name="{}" pos="{}" quat="{}">
      <inertial pos="{}" mass="{}" fullinertia="{}"/>)",
                                l.name, pos, l.quat, l.com, l.mass, l.inertia);
  if (l.joint) xml += fmt::format(R"(
      <joint name="{}" range="{}"/>)", l.joint, l.range);
  return xml + "\n        " + l.geoms;
}

}  // namespace

std::string panda_body_xml() {
  // The chain of kLinks, then (fixed, §2.1) link8 + panda_hand 0.107 along link7's z, rotated
  // -pi/4 about z, with the TCP site 0.1034 further and the two fingers at 0.0584.
  std::string xml = R"(
    <body name="panda_base" childclass="panda">)";
  const std::string base = fmt::format("{} {} {}", kPandaBasePos[0], kPandaBasePos[1], kPandaBasePos[2]);
  for (const Link& l : kLinks) xml += link_open_xml(l, l.joint ? l.pos : base);
  xml += fmt::format(R"(
      <body name="panda_hand" pos="0 0 0.107" quat="0.92387953 0 0 -0.38268343">
        <inertial pos="-0.01 0 0.03" mass="0.73" diaginertia="0.001 0.0025 0.0017"/>
        <geom type="box" pos="0 0 0.02" size="0.025 0.1 0.033" material="panda_white"/>
        <site name="{}" pos="0 0 0.1034" size="0.005" group="4"/>{}{}
      </body>)",
                     kTcpSite, finger_xml(kLeftFingerBody, "panda_finger_joint1", 1.0),
                     finger_xml(kRightFingerBody, "panda_finger_joint2", -1.0));
  for (size_t i = 0; i <= std::size(kLinks); ++i) xml += "\n    </body>";
  return xml + "\n";
}

std::string panda_actuator_xml() {
  // §3.3: Kp 1000 and a force limit of 100 for all 9 joints (the damping Kd = 100 is the joint
  // damping). §3.1: the gripper target range is [-0.01, 0.04] m (below the 0 limit squeezes).
  std::string xml = "\n  <actuator>\n";
  for (int i = 0; i < kRobotJoints; ++i) {
    const bool finger = i >= kArmJoints;
    xml += fmt::format(
        R"(    <position name="{0}" joint="{0}" kp="1000" forcelimited="true" forcerange="-100 100" ctrllimited="{1}" ctrlrange="{2}"/>
)",
        kPandaJointNames[i], finger ? "true" : "false", finger ? "-0.01 0.04" : "0 0");
  }
  return xml + "  </actuator>\n";
}

}  // namespace hrssm::env::manip
