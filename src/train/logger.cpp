#include "train/logger.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "common/error.h"
#include "common/run_dir.h"

namespace hrssm::train {

namespace {

bool ends_mid_line(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in || in.tellg() <= 0) return false;
  in.seekg(-1, std::ios::end);
  return in.get() != '\n';
}

}  // namespace

Logger::Logger(const std::string& logdir, bool tensorboard) {
  if (logdir.empty()) return;
  std::filesystem::create_directories(logdir);
  metrics_path_ = (std::filesystem::path(logdir) / kRunMetricsFile).string();
  const bool torn = ends_mid_line(metrics_path_);
  jsonl_.open(metrics_path_, std::ios::app);
  if (!jsonl_) throw UsageError("cannot write metrics file '" + metrics_path_ + "'");
  // A run killed mid-write left half a row: end it, so the next row starts on its own line
  // (readers skip the broken one).
  if (torn) jsonl_ << '\n';
  if (tensorboard) tb_ = std::make_unique<TfEventWriter>(logdir);
}

void Logger::scalar(const std::string& name, double value) {
  Mean& m = means_[name];
  m.sum += value;
  ++m.count;
}

void Logger::scalars(const std::map<std::string, torch::Tensor>& metrics, const std::string& prefix) {
  torch::NoGradGuard no_grad;
  for (const auto& [key, value] : metrics) {
    TensorMean& m = tensor_means_[prefix + key];
    const torch::Tensor v = value.detach().to(torch::kFloat32).reshape({});
    m.sum = m.sum.defined() ? m.sum + v : v.clone();
    ++m.count;
  }
}

std::map<std::string, double> Logger::collect_means() {
  std::map<std::string, double> out;
  for (const auto& [name, m] : means_) out[name] = m.sum / static_cast<double>(m.count);
  if (!tensor_means_.empty()) {
    // One device-to-host copy for all tensor metrics (they may live on different devices only
    // in unusual setups; move each to the first one's device).
    std::vector<torch::Tensor> sums;
    const auto device = tensor_means_.begin()->second.sum.device();
    for (const auto& entry : tensor_means_) sums.push_back(entry.second.sum.to(device));
    const torch::Tensor host = torch::stack(sums).to(torch::kCPU, torch::kFloat64);
    const double* values = host.data_ptr<double>();
    size_t i = 0;
    for (const auto& [name, m] : tensor_means_) {
      const double mean = values[i++] / static_cast<double>(m.count);
      // A name logged both ways averages over both kinds of samples.
      if (means_.count(name)) {
        const Mean& s = means_[name];
        out[name] = (s.sum + mean * m.count) / static_cast<double>(s.count + m.count);
      } else {
        out[name] = mean;
      }
    }
  }
  return out;
}

void Logger::reduce(const std::function<void(std::map<std::string, double>&)>& reduce) {
  std::map<std::string, double> means = collect_means();
  reduce(means);
  means_.clear();
  tensor_means_.clear();
  for (const auto& [name, value] : means) means_[name] = Mean{value, 1};
}

void Logger::write(int64_t step) {
  if (means_.empty() && tensor_means_.empty()) return;
  last_ = collect_means();
  means_.clear();
  tensor_means_.clear();
  if (!jsonl_.is_open()) return;  // in memory only
  nlohmann::ordered_json line;
  line["step"] = step;
  std::vector<std::pair<std::string, float>> tb_scalars;
  for (const auto& [name, value] : last_) {
    line[name] = value;  // NaN/inf become null in JSON
    tb_scalars.emplace_back(name, static_cast<float>(value));
  }
  jsonl_ << line.dump() << '\n';
  jsonl_.flush();
  if (!jsonl_) throw IoError("cannot append to the metrics file (disk full?)");
  if (tb_) {
    tb_->write_scalars(step, tb_scalars);
    tb_->flush();
  }
}

ProgressLine::ProgressLine(int64_t total_steps, int64_t start_step)
    : total_(total_steps), start_step_(start_step), last_step_(start_step),
      start_time_(Clock::now()), last_time_(start_time_) {}

std::string ProgressLine::line(int64_t step, const std::map<std::string, double>& shown) {
  const auto now = Clock::now();
  const double interval = std::chrono::duration<double>(now - last_time_).count();
  const double elapsed = std::chrono::duration<double>(now - start_time_).count();
  const double fps = interval > 0 ? (step - last_step_) / interval : 0.0;
  const double mean_rate = elapsed > 0 ? (step - start_step_) / elapsed : 0.0;
  const double eta = mean_rate > 0 ? (total_ - step) / mean_rate : -1.0;
  last_step_ = step;
  last_time_ = now;
  return format(step, total_, fps, eta, shown);
}

std::string ProgressLine::format(int64_t step, int64_t total, double fps, double eta_seconds,
                                 const std::map<std::string, double>& shown) {
  char buf[128];
  const double percent = total > 0 ? 100.0 * static_cast<double>(step) / static_cast<double>(total) : 0.0;
  std::snprintf(buf, sizeof buf, "[%5.1f%%] %lld/%lld frames | %.0f fps | ETA %s", percent,
                static_cast<long long>(step), static_cast<long long>(total), fps, format_duration(eta_seconds).c_str());
  std::string out = buf;
  for (const auto& [name, value] : shown) {
    std::snprintf(buf, sizeof buf, " | %s %.4g", name.c_str(), value);
    out += buf;
  }
  return out;
}

}  // namespace hrssm::train
