// Metrics logging: metrics.jsonl (one JSON object per log step) and TensorBoard scalars.
//
// Values given between two write() calls are averaged (the reference logs the mean of every
// metric since the last log). Tensor metrics (0-dim, any device) are summed on their device and
// read back once per write(), so the training step never waits for the device.
#pragma once

#include <torch/torch.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "common/duration.h"
#include "train/tfevents.h"

namespace hrssm::train {

class Logger {
 public:
  // Creates logdir if needed; appends to <logdir>/metrics.jsonl; tensorboard adds an event file.
  // An empty logdir keeps the means in memory only (write() then just starts new averages): the
  // logger of a data-parallel rank other than 0, whose means reduce() hands to rank 0's.
  explicit Logger(const std::string& logdir, bool tensorboard = true);

  void scalar(const std::string& name, double value);
  // Every entry of a metrics map, as name = prefix + key.
  void scalars(const std::map<std::string, torch::Tensor>& metrics, const std::string& prefix = "");

  // Writes {"step": step, name: mean, ...} (names sorted) and the same scalars to TensorBoard,
  // then starts new averages. Nothing is written when nothing was logged.
  void write(int64_t step);

  // Replaces the means logged since the last write() by reduce(means) (data-parallel training
  // averages them over the ranks there); write() then writes those.
  void reduce(const std::function<void(std::map<std::string, double>&)>& reduce);

  // The values of the last write(), for a console line.
  const std::map<std::string, double>& last() const { return last_; }
  std::string metrics_path() const { return metrics_path_; }
  std::string tensorboard_path() const { return tb_ ? tb_->path() : ""; }
  // The event file for media summaries (nullptr without TensorBoard or in memory only).
  TfEventWriter* tensorboard() { return tb_.get(); }

 private:
  struct Mean {
    double sum = 0.0;
    int64_t count = 0;
  };
  struct TensorMean {
    torch::Tensor sum;  // on the metric's device
    int64_t count = 0;
  };
  std::map<std::string, double> collect_means();

  std::string metrics_path_;
  std::ofstream jsonl_;
  std::unique_ptr<TfEventWriter> tb_;
  std::map<std::string, Mean> means_;
  std::map<std::string, TensorMean> tensor_means_;
  std::map<std::string, double> last_;
};

// A console progress line: "[ 12.5%] 125000/1000000 frames | 310 fps | ETA 47m02s | key value ...".
class ProgressLine {
 public:
  explicit ProgressLine(int64_t total_steps, int64_t start_step = 0);
  // FPS over the interval since the previous call (or the start); ETA from the mean rate
  // since the start.
  std::string line(int64_t step, const std::map<std::string, double>& shown = {});
  // The same from explicit numbers (for tests and custom clocks).
  static std::string format(int64_t step, int64_t total, double fps, double eta_seconds,
                            const std::map<std::string, double>& shown);

 private:
  using Clock = std::chrono::steady_clock;
  int64_t total_, start_step_, last_step_;
  Clock::time_point start_time_, last_time_;
};

}  // namespace hrssm::train
