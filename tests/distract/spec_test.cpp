#include <gtest/gtest.h>

#include "common/error.h"
#include "distract/spec.h"
#include "env/task.h"

namespace hrssm::distract {
namespace {

TEST(Spec, ModesParse) {
  for (const auto& m : distraction_modes()) EXPECT_EQ(parse_mode(m), m);
  EXPECT_EQ(parse_mode("sensor_cs"), "camera");
  EXPECT_EQ(distraction_modes().size(), 9u);
  try {
    parse_mode("videos");
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("'videos'"), std::string::npos);
  }
}

TEST(Spec, Difficulty) {
  EXPECT_DOUBLE_EQ(parse_difficulty("easy"), 0.1);
  EXPECT_DOUBLE_EQ(parse_difficulty("medium"), 0.2);
  EXPECT_DOUBLE_EQ(parse_difficulty("hard"), 0.3);
  EXPECT_DOUBLE_EQ(parse_difficulty("0.025"), 0.025);
  EXPECT_DOUBLE_EQ(parse_difficulty("1"), 1.0);
  for (const char* bad : {"", "0", "-0.1", "1.5", "0.1x", "extreme", "nan"})
    EXPECT_THROW(parse_difficulty(bad), UsageError) << bad;
}

TEST(Spec, DcsVideoCountFollowsThePortTable) {
  // {0.025, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5} -> {2, 2, 4, 6, 8, all, all, all}; 0 = all.
  const double s[] = {0.025, 0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5};
  const int n[] = {2, 2, 4, 6, 8, 0, 0, 0};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(dcs_video_count(s[i]), n[i]) << s[i];
}

TEST(Spec, DefaultsPerMode) {
  DistractionSpec s;
  s.mode = "video";
  EXPECT_EQ(effective_key(s), "segmentation");
  EXPECT_EQ(effective_playback(s), "stream");
  s.mode = "video_hard";
  EXPECT_EQ(effective_key(s), "green");
  EXPECT_EQ(effective_playback(s), "sequence");
  s.mode = "images";
  EXPECT_EQ(effective_playback(s), "episode");
  s.key = "blue";
  EXPECT_EQ(effective_key(s), "blue");
  EXPECT_EQ(s.source, "procedural");
}

TEST(Spec, ValidateRejectsBadFields) {
  auto bad = [](auto edit) {
    DistractionSpec s;
    s.mode = "video";
    edit(s);
    EXPECT_THROW(validate(s), UsageError);
  };
  bad([](DistractionSpec& s) { s.mode = "fog"; });
  bad([](DistractionSpec& s) { s.key = "red"; });
  bad([](DistractionSpec& s) { s.playback = "shuffle"; });
  bad([](DistractionSpec& s) { s.playback = "sequence"; });  // only video_easy/hard
  bad([](DistractionSpec& s) { s.difficulty = 0; });
  bad([](DistractionSpec& s) { s.width = 0; });
  bad([](DistractionSpec& s) { s.total_frames = 0; });
  bad([](DistractionSpec& s) { s.cache_mb = 0; });
  DistractionSpec ok;
  ok.mode = "video";
  EXPECT_NO_THROW(validate(ok));
  ok.mode = "camera";
  ok.playback = "stream";  // stream is for video only
  EXPECT_THROW(validate(ok), UsageError);
}

TEST(Spec, EvalSpecOverridesOnlyWhatIsGiven) {
  DistractionSpec train;
  train.mode = "video";
  train.source = "A/";
  train.color = true;
  DistractionSpec e = eval_spec(train, "", "B/");
  EXPECT_EQ(e.mode, "video");
  EXPECT_EQ(e.source, "B/");
  EXPECT_TRUE(e.color);
  e = eval_spec(train, "sensor_cs", "");
  EXPECT_EQ(e.mode, "camera");
  EXPECT_EQ(e.source, "A/");
  EXPECT_THROW(eval_spec(train, "bogus", ""), UsageError);
  train.playback = "stream";
  e = eval_spec(train, "video_hard", "");
  EXPECT_EQ(effective_playback(e), "sequence");
  EXPECT_NO_THROW(validate(e));
  EXPECT_EQ(eval_spec(train, "", "").playback, "stream");
}

TEST(Spec, Describe) {
  DistractionSpec s;
  EXPECT_EQ(describe(s), "none");
  s.mode = "video";
  EXPECT_EQ(describe(s), "video(source=procedural, key=segmentation, playback=stream, grey)");
}

TEST(Spec, FactoryChecksModeDomainAndSource) {
  auto cartpole = env::make_task("cartpole_swingup");
  auto hopper = env::make_task("hopper_stand");
  DistractionSpec s;
  EXPECT_EQ(make_distraction(s, *cartpole, 1), nullptr);  // none
  s.mode = "distracting_cs";
  EXPECT_NE(make_distraction(s, *cartpole, 1), nullptr);
  try {
    make_distraction(s, *hopper, 1);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("hopper"), std::string::npos);
  }
  s.mode = "camera";
  EXPECT_THROW(make_distraction(s, *hopper, 1), UsageError);
  s.mode = "video";
  s.source = "/nonexistent/hrssm/videos";
  try {
    make_distraction(s, *cartpole, 1);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/hrssm/videos"), std::string::npos);
  }
  s.source = "procedural:x";
  EXPECT_THROW(make_distraction(s, *cartpole, 1), UsageError);
  for (const char* mode : {"video", "color_easy", "color_hard", "video_easy", "video_hard", "camera", "images"}) {
    DistractionSpec t;
    t.mode = mode;
    EXPECT_NE(make_distraction(t, *cartpole, 1), nullptr) << mode;
  }
}

}  // namespace
}  // namespace hrssm::distract
