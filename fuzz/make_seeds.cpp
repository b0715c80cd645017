// Writes the seed corpora of the harnesses (fuzz/corpus/<target>/) with the project's own
// writers, so that every seed is a file this program could have produced. Run by
// scripts/fuzz.sh --seeds; the output is small enough to commit (a few KB per target).
//
//   fuzz_make_seeds <corpus dir>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <vector>

#include "common/checkpoint_frame.h"
#include "common/config.h"
#include "common/rng_json.h"
#include "io/image.h"
#include "io/npy.h"
#include "io/video_writer.h"
#include "sweep/manifest.h"

namespace fs = std::filesystem;
using namespace hrssm;

namespace {

void write_text(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

void config_seeds(const fs::path& out) {
  write_text(out / "config_yaml/small", Config::load({"small"}, {"seed=3"}).to_yaml());
  write_text(out / "config_yaml/partial", "config_version: 2\nseed: 1\nrssm:\n  deter: 64\n");
  write_text(out / "config_yaml/v1_flat", "seed: 5\nbatch_size: 4\n");
  write_text(out / "config_set/a", "seed=3\nrssm.deter=256\nbatch_size=1e2\n");
  write_text(out / "config_set/lists", "task=dmc_cartpole_swingup\nlr=3e-4\nflag=[a, b]\nx=\"quoted\"\n");
}

void npy_seeds(const fs::path& out) {
  fs::create_directories(out / "npy");
  const std::vector<float> f = {1.f, 2.f, 3.f, 4.f, 5.f, 6.f};
  io::write_npy((out / "npy/f4_2x3").string(), io::NpyDtype::F4, {2, 3}, f.data());
  const std::vector<uint8_t> u = {1, 0, 1};
  io::write_npy((out / "npy/u1_3").string(), io::NpyDtype::U1, {3}, u.data());
  io::write_npy((out / "npy/scalar").string(), io::NpyDtype::F8, {}, std::vector<double>{0.5}.data());
}

io::Image gradient(int w, int h, int c) {
  io::Image img(w, h, c);
  for (size_t i = 0; i < img.data.size(); ++i) img.data[i] = static_cast<uint8_t>(i * 37);
  return img;
}

void image_seeds(const fs::path& out) {
  fs::create_directories(out / "png");
  io::write_png((out / "png/rgb.png").string(), gradient(5, 3, 3));
  io::write_png((out / "png/grey.png").string(), gradient(4, 4, 1));
  io::write_png((out / "png/rgba.png").string(), gradient(2, 3, 4));
}

// One video per container, prefixed with the harness's mode byte (the extension's index).
void media_seeds(const fs::path& out) {
  const char* const exts[] = {"mp4", "mkv", "avi", "webm", "mov", "png", "jpg"};
  const fs::path tmp = fs::temp_directory_path() / "hrssm-fuzz-seeds";
  fs::create_directories(tmp);
  fs::create_directories(out / "media");
  const io::Image frame = gradient(8, 8, 3);
  for (int i = 0; i < 7; ++i) {
    const fs::path file = tmp / (std::string("seed.") + exts[i]);
    {
      io::VideoWriter w(file.string(), 8, 8, 10.0);
      for (int f = 0; f < 2; ++f) w.write(frame.data.data());
      w.close();
    }
    std::ifstream in(file, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    write_text(out / "media" / exts[i], std::string(1, static_cast<char>(i)) + bytes);
  }
  fs::remove_all(tmp);
}

void run_file_seeds(const fs::path& out) {
  write_text(out / "metrics/rows", "{\"step\": 0, \"train_return\": 1.5}\n{\"step\": 1000, \"eval_return\": 3}\n"
                                   "{\"step\": 500, \"model_loss\": 0.25}\n{\"step\": 20");
  sweep::Manifest m;
  sweep::RunRecord r;
  r.run.name = "cartpole-none-dreamer-s0";
  r.run.agent = "dreamer";
  r.run.task = "cartpole_swingup";
  r.run.distraction = "none";
  r.run.varied = {{"rssm.deter", "256"}};
  r.run.train_args = {"--task", "cartpole_swingup"};
  r.logdir = "runs/" + r.run.name;
  r.steps = 1000;
  r.status = sweep::RunStatus::kDone;
  m.runs = {r};
  fs::create_directories(out / "sweep_manifest");
  sweep::write_manifest(out / "sweep_manifest", m);
  write_text(out / "sweep_spec/grid.yaml", "agents: [dreamer, hrssm]\ntasks: cartpole_swingup\nseeds: [0, 1]\n"
                                           "distractions: none,dcs_color\nsteps: 1000\nset: {seed_offset: 1}\n"
                                           "vary: {rssm.deter: [256, 512]}\njobs: 2\n");
}

void checkpoint_seeds(const fs::path& out) {
  nlohmann::json meta = {{"policy_steps", 10}, {"agent", "dreamer"}, {"rng_driver", rng_to_json(Rng(3))}};
  const std::string payload = meta.dump();
  write_text(out / "checkpoint/framed", checkpoint_frame_header(payload) + payload);
  write_text(out / "checkpoint/meta", payload);  // the harness frames inputs starting with '{'
  write_text(out / "checkpoint/legacy", "PK\x03\x04");
}

// The layout Replay::save writes, for the options fuzz_replay_index expects (2x2x3, 2 actions).
void replay_seeds(const fs::path& out) {
  const nlohmann::json index = {
      {"version", 1}, {"height", 2}, {"width", 2}, {"channels", 3}, {"action_dim", 2}, {"next_episode_id", 2},
      {"rng", rng_to_json(Rng(21))},
      {"chunks", {{{"id", 0}, {"used", 3}, {"capacity", 3}, {"bytes", 66}, {"crc32c", 123}},
                  {{"id", 2}, {"used", 1}, {"capacity", 3}, {"bytes", 22}, {"crc32c", 7}}}},
      {"episodes", {{{"id", 0}, {"env", 0}, {"finished", true}, {"length", 4}, {"spans", {{0, 0, 3}, {2, 0, 1}}}},
                    {{"id", 1}, {"env", 1}, {"finished", false}, {"length", 0}, {"spans", nlohmann::json::array()}}}}};
  write_text(out / "replay_index/index.json", index.dump());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_make_seeds <corpus dir>\n";
    return 2;
  }
  const fs::path out = argv[1];
  config_seeds(out);
  npy_seeds(out);
  image_seeds(out);
  media_seeds(out);
  run_file_seeds(out);
  checkpoint_seeds(out);
  replay_seeds(out);
  return 0;
}
