// Backgrounds of the manipulation tasks (the reference's recommended photo backgrounds): a still photo
// per episode behind the robot and objects by the segmentation key, seeded, never over the
// robot; `images` is the tasks' default when a source is given; every mode runs on them.
#include <gtest/gtest.h>

#include <cstring>
#include <set>

#include "common/config.h"
#include "distract/spec.h"
#include "env_fixtures.h"
#include "test_util.h"
#include "support/media.h"

using namespace hrssm;
using namespace hrssm::distract;
using namespace hrssm::distract::testing;

namespace {

// Three flat-colour "photos".
const std::array<std::array<uint8_t, 3>, 3> kColours{{{250, 10, 10}, {10, 250, 10}, {10, 10, 250}}};

void write_photos(const ScratchDir& dir) {
  for (size_t i = 0; i < kColours.size(); ++i)
    write_png_image(dir.file("photo" + std::to_string(i) + ".png"), 96, 96, kColours[i][0], kColours[i][1],
                    kColours[i][2]);
}

DistractionSpec images_spec(const std::string& source) {
  DistractionSpec s;
  s.mode = "images";
  s.source = source;
  s.width = s.height = 64;
  return s;
}

// Index of the photo colour a background pixel shows, -1 if none.
int colour_of(const uint8_t* px) {
  for (size_t i = 0; i < kColours.size(); ++i)
    if (std::abs(px[0] - kColours[i][0]) < 3 && std::abs(px[1] - kColours[i][1]) < 3 && std::abs(px[2] - kColours[i][2]) < 3)
      return static_cast<int>(i);
  return -1;
}

}  // namespace

TEST(ManipBackground, PhotoBehindTheRobotNeverOverIt) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir("manip_photos");
  write_photos(dir);
  for (const char* task : {"lift_cube", "turn_faucet"}) {
    SCOPED_TRACE(task);
    auto clean = std::make_unique<env::Env>(env::make_task(task), render_config(true), 5);
    auto photo = distracted_env(task, images_spec(dir.str()), 5);
    std::set<int> seen;
    for (int episode = 0; episode < 8; ++episode) {
      const env::TimeStep& c = clean->reset();
      const env::TimeStep& p = photo->reset();
      int background = 0, colour = -2;
      for (int i = 0; i < 64 * 64; ++i) {
        const uint8_t* pp = p.image.data() + 3 * i;
        if (c.segmentation[i] >= 0) {  // robot, cube or faucet: untouched
          ASSERT_EQ(0, std::memcmp(pp, c.image.data() + 3 * i, 3)) << "pixel " << i;
          continue;
        }
        ++background;
        const int k = colour_of(pp);
        ASSERT_GE(k, 0) << "pixel " << i;
        if (colour == -2) colour = k;
        ASSERT_EQ(k, colour) << "one photo per episode";
      }
      EXPECT_GT(background, 0.7 * 64 * 64);  // §6.2: ~85 % of the frame is background
      EXPECT_LT(background, 0.95 * 64 * 64);
      seen.insert(colour);
      // Static within the episode.
      const env::TimeStep& s = photo->step(std::vector<float>(7, 0.f));
      EXPECT_EQ(colour_of(s.image.data()), colour);  // the top-left corner is sky in both tasks
    }
    EXPECT_GE(seen.size(), 2u);  // a new draw per reset
  }
}

TEST(ManipBackground, ChoiceIsSeeded) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ScratchDir dir("manip_seeded");
  write_photos(dir);
  auto sequence = [&](uint64_t seed) {
    auto e = distracted_env("lift_cube", images_spec(dir.str()), seed);
    e->reset(seed);
    std::vector<int> out;
    for (int k = 0; k < 6; ++k) out.push_back(colour_of(e->reset().image.data()));
    return out;
  };
  EXPECT_EQ(sequence(11), sequence(11));
  EXPECT_NE(sequence(11), sequence(12));
}

TEST(ManipBackground, ImagesIsTheDefaultWhenASourceIsGiven) {
  ScratchDir dir("manip_default");
  write_photos(dir);
  const std::string src = "distraction.source=" + dir.str();
  EXPECT_EQ(distractions_from_config(Config::load({}, {"task=lift_cube", src})).train.mode, "images");
  EXPECT_EQ(distractions_from_config(Config::load({}, {"task=rms_turn_faucet", src})).train.mode, "images");
  EXPECT_EQ(distractions_from_config(Config::load({}, {"task=walker_walk", src})).train.mode, "none");
  EXPECT_EQ(distractions_from_config(Config::load({}, {"task=lift_cube"})).train.mode, "none");
  EXPECT_EQ(distractions_from_config(Config::load({"maniskill"})).train.mode, "images");  // procedural
  EXPECT_EQ(distractions_from_config(Config::load({}, {"task=lift_cube", src, "distraction.mode=color_easy"}))
                .train.mode,
            "color_easy");
}

TEST(ManipBackground, EveryModeRunsOnBothTasks) {
  for (const char* task : {"lift_cube", "turn_faucet"}) {
    for (const std::string& mode : distraction_modes()) {
      SCOPED_TRACE(std::string(task) + " " + mode);
      DistractionSpec s;
      s.mode = mode;
      s.width = s.height = 64;
      s.sky_size = 32;
      s.total_frames = 20;
      auto e = std::make_unique<env::Env>(env::make_task(task), render_config(false), 3);
      if (mode != "none") e->set_hook(make_distraction(s, e->task(), 3));
      const env::TimeStep& first = e->reset();
      ASSERT_EQ(first.image.size(), 64u * 64 * 3);
      for (int k = 0; k < 3; ++k) e->step(std::vector<float>{0.2f, 0, 0, 0, 0, 0, 1});
      EXPECT_EQ(e->last().agent_step, 3);
    }
  }
}
