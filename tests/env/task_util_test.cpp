// The joint randomiser of docs/tasks.md §1.7 and the small task helpers (env/task_util.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "common/rng.h"
#include "env/env.h"
#include "env/task_util.h"

using namespace hrssm;
using namespace hrssm::env;

namespace {

// One joint of each kind the randomiser distinguishes, in this order.
const char* kJointsXml = R"(<mujoco>
  <worldbody>
    <body name="a"><joint name="hinge_limited" type="hinge" limited="true" range="-30 60"/>
      <geom size=".1"/>
      <body name="b"><joint name="hinge_free" type="hinge"/><geom size=".1"/>
        <body name="c"><joint name="slide_limited" type="slide" limited="true" range="0.2 0.5"/><geom size=".1"/>
          <body name="d"><joint name="slide_free" type="slide"/><geom size=".1"/></body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>)";

struct Model {
  explicit Model(const char* xml) : m(compile_mjcf(xml)), d(mj_makeData(m)) {}
  ~Model() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  mjModel* m;
  mjData* d;
};

}  // namespace

TEST(RandomizeLimitedJoints, OneDrawPerJointInJointOrder) {
  Model model(kJointsXml);
  model.d->qpos[3] = 0.3;  // an unlimited slide keeps whatever it had
  Rng rng(5), expect(5);
  randomize_limited_joints(model.m, model.d, rng);
  const double deg = M_PI / 180.0;
  EXPECT_EQ(model.d->qpos[0], expect.uniform(-30 * deg, 60 * deg));
  EXPECT_EQ(model.d->qpos[1], expect.uniform(-M_PI, M_PI));
  EXPECT_EQ(model.d->qpos[2], expect.uniform(0.2, 0.5));
  EXPECT_EQ(model.d->qpos[3], 0.3);
  // Exactly three draws were used: both streams are at the same point.
  EXPECT_EQ(rng.next_u64(), expect.next_u64());
}

TEST(RandomizeLimitedJoints, StaysInRangeAndSpreads) {
  Model model(kJointsXml);
  Rng rng(9);
  double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
  for (int i = 0; i < 200; ++i) {
    randomize_limited_joints(model.m, model.d, rng);
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], model.d->qpos[k]);
      hi[k] = std::max(hi[k], model.d->qpos[k]);
    }
  }
  const double deg = M_PI / 180.0;
  EXPECT_GE(lo[0], -30 * deg);
  EXPECT_LE(hi[0], 60 * deg);
  EXPECT_GT(hi[0] - lo[0], 0.9 * 90 * deg);
  EXPECT_GE(lo[1], -M_PI);
  EXPECT_LE(hi[1], M_PI);
  EXPECT_GT(hi[1] - lo[1], 0.9 * 2 * M_PI);
  EXPECT_GE(lo[2], 0.2);
  EXPECT_LE(hi[2], 0.5);
  EXPECT_GT(hi[2] - lo[2], 0.27);
}

TEST(RandomizeLimitedJoints, RejectsBallAndFreeJoints) {
  Model ball(R"(<mujoco><worldbody><body><joint name="shoulder" type="ball"/><geom size=".1"/></body></worldbody></mujoco>)");
  Rng rng(1);
  try {
    randomize_limited_joints(ball.m, ball.d, rng);
    FAIL() << "expected a throw";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("shoulder"), std::string::npos) << e.what();
  }
  Model free(R"(<mujoco><worldbody><body><freejoint name="root"/><geom size=".1"/></body></worldbody></mujoco>)");
  EXPECT_THROW(randomize_limited_joints(free.m, free.d, rng), std::logic_error);
}

TEST(TaskUtil, AccessorsReadTheRightFields) {
  Model model(kJointsXml);
  model.d->qpos[0] = 0.4;  // body a pitched about z by 0.4 (default hinge axis)
  mj_forward(model.m, model.d);
  Physics p{model.m, model.d};
  EXPECT_NEAR(body_xmat(p, 1, 0, 0), std::cos(0.4), 1e-12);
  EXPECT_NEAR(body_xmat(p, 1, 1, 0), std::sin(0.4), 1e-12);
  EXPECT_NEAR(body_xmat(p, 1, 0, 1), -std::sin(0.4), 1e-12);
  EXPECT_EQ(body_z(p, 1), p.d->xpos[5]);
  EXPECT_EQ(body_com_z(p, 1), p.d->xipos[5]);
  std::vector<double> out{7.0};
  const double v[] = {1.0, 2.0};
  append(out, v, 2);
  EXPECT_EQ(out, (std::vector<double>{7.0, 1.0, 2.0}));
}

TEST(TaskUtil, XmlNumbersRoundTrip) {
  const double v[] = {0.1, -2.0, 1.0 / 3.0};
  const std::string s = xml_numbers(v, 3);
  char* end = nullptr;
  const char* c = s.c_str();
  for (double x : v) {
    EXPECT_EQ(std::strtod(c, &end), x);
    c = end;
  }
  EXPECT_EQ(*end, '\0');
  EXPECT_EQ(xml_numbers(v, 0), "");
}
