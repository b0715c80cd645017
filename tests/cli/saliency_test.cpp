// `hrssm saliency` end to end: train a tiny debug run, render its Grad-CAM maps, and check the
// files (one PNG per observation of the episode, at 4x the image size, and the mp4), the JSON
// line (the episode is the one `hrssm eval` plays), a distraction override, and bad input.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "io/image.h"
#include "io/video_reader.h"
#include "support/media.h"
#include "support/program.h"

namespace hrssm {
namespace {

namespace fs = std::filesystem;

using Result = test_support::ProgramResult;

int count_pngs(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".png";
  return n;
}

class SaliencyCommand : public test_support::ProgramTest {
 protected:
  // A debug run of `agent` on cartpole_swingup: 120 frames, 50-step episodes, 64x64 frames.
  void train(const std::string& agent) const {
    const Result r = hrssm("train --preset debug --agent " + agent + " --task cartpole_swingup --threads 1 --quiet "
                           "--steps 120 --logdir " + logdir_);
    ASSERT_EQ(r.code, 0) << r.err;
  }

  const std::string logdir_ = (dir_ / "run").string();
};

TEST_F(SaliencyCommand, WritesAFramePerObservationAndTheVideo) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ASSERT_NO_FATAL_FAILURE(train("hrssm"));
  const fs::path out = dir_ / "maps";
  Result r = hrssm("saliency --logdir " + logdir_ + " --out " + out.string() + " --threads 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("saliency: episode 1/1: 50 steps"), std::string::npos) << r.err;  // progress
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["agent"], "hrssm");
  EXPECT_EQ(j["target"], "reward");
  EXPECT_EQ(j["episodes"], 1);
  EXPECT_EQ(j["lengths"][0], 50);  // time limit 100 frames at action repeat 2
  EXPECT_EQ(j["frames_written"], 51);  // the reset frame and every step's frame
  EXPECT_EQ(j["frames"], 120);         // as eval prints it: the frames the run trained on
  EXPECT_EQ(count_pngs(out), 51);
  EXPECT_EQ(j["first_frame"], (out / "frame_0000.png").string());
  EXPECT_EQ(j["last_frame"], (out / "frame_0050.png").string());
  EXPECT_EQ(j["video"], (out / "saliency.mp4").string());
  EXPECT_EQ(j["width"], 256);
  for (const std::string name : {"frame_0000.png", "frame_0050.png"}) {
    const io::Image img = io::read_png((out / name).string());
    EXPECT_EQ(img.width, 256);
    EXPECT_EQ(img.height, 256);
    EXPECT_EQ(img.channels, 3);
  }
  ASSERT_TRUE(fs::exists(out / "saliency.mp4"));
  EXPECT_GT(fs::file_size(out / "saliency.mp4"), 0u);
  io::VideoReader video((out / "saliency.mp4").string());
  EXPECT_EQ(video.read_all().size(), 51u);
  EXPECT_LT(j["zero_maps"].get<int>(), 51);  // the trained reward head reads the image somewhere
  EXPECT_EQ(j["distraction"], "none");
  EXPECT_TRUE(j["overrides"].empty()) << j.dump();

  // The episode is the one `hrssm eval` plays: the same return.
  r = hrssm("eval --logdir " + logdir_ + " --episodes 1 --threads 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["mean"].get<double>(), j["return"].get<double>(), 1e-9);
}

TEST_F(SaliencyCommand, ValueTargetOfDreamerUnderAnotherDistraction) {
  HRSSM_SKIP_WITHOUT_MEDIA();
  ASSERT_NO_FATAL_FAILURE(train("dreamerv3"));
  const fs::path out = dir_ / "maps";
  const Result r = hrssm("saliency --logdir " + logdir_ + " --out " + out.string() +
                         " --threads 1 --target value --distraction color_hard --scale 2");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["agent"], "dreamerv3");
  EXPECT_EQ(j["target"], "value");
  EXPECT_EQ(j["distraction"].get<std::string>().rfind("color_hard", 0), 0u) << j.dump();
  EXPECT_EQ(j["overrides"]["distraction.eval_mode"]["now"], "color_hard") << j.dump();
  EXPECT_EQ(count_pngs(out), 51);
  EXPECT_EQ(io::read_png((out / "frame_0007.png").string()).width, 128);
}

TEST_F(SaliencyCommand, BadInputIsAUsageError) {
  Result r = hrssm("saliency --logdir " + (dir_ / "no_such_run").string() + " --out " + (dir_ / "o").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no_such_run"), std::string::npos) << r.err;
  fs::create_directories(logdir_);  // the target is checked before the run is read
  r = hrssm("saliency --logdir " + logdir_ + " --out " + (dir_ / "o").string() + " --target nosuch");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("target must be reward or value, not 'nosuch'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "o"));  // nothing written
  r = hrssm("saliency --logdir " + logdir_);  // --out is required
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace hrssm
