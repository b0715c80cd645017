#include "train/collective.h"

#include <algorithm>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>

namespace hrssm::train {

std::vector<double> GroupCollective::sum(std::vector<double> values) {
  if (values.empty()) return values;
  torch::Tensor t = torch::tensor(values, torch::kFloat64);
  if (device_.is_cuda()) t = t.to(device_);
  group_.all_reduce_sum(t);
  t = t.to(torch::kCPU);
  std::copy(t.data_ptr<double>(), t.data_ptr<double>() + t.numel(), values.begin());
  return values;
}

int64_t GroupCollective::max(int64_t value) {
  return group_.all_gather(torch::tensor({value}, torch::kInt64).to(device_)).max().item<int64_t>();
}

bool GroupCollective::any(bool flag) { return sum({flag ? 1.0 : 0.0})[0] > 0.0; }

void GroupCollective::sync_gradients(agent::Agent& agent, int64_t bucket_bytes) {
  agent.set_gradient_sync(&group_, bucket_bytes);
}

void GroupCollective::broadcast_parameters(agent::Agent& agent) { agent.broadcast_parameters(group_); }

void GroupCollective::average_logged(Logger& logger) {
  logger.reduce([this](std::map<std::string, double>& means) {
    // The names must be the same on every rank: a count and a checksum of them travel along.
    std::vector<double> v;
    uint64_t names = 0;
    for (const auto& [name, value] : means) {
      v.push_back(value);
      names = names * 1099511628211ull + std::hash<std::string>{}(name);
    }
    v.push_back(static_cast<double>(means.size()));
    v.push_back(static_cast<double>(names & 0xFFFFF));  // exact in a double, also times the world size
    const std::vector<double> sums = sum(v);
    const double n = static_cast<double>(size());
    if (sums[v.size() - 2] != n * v[v.size() - 2] || sums.back() != n * v.back())
      throw std::logic_error("driver: the ranks logged different metrics; cannot average them");
    size_t i = 0;
    for (auto& entry : means) entry.second = sums[i++] / n;
  });
}

std::unique_ptr<Collective> make_collective(dist::Group* group, torch::Device device) {
  if (!group) return std::make_unique<SingleProcess>();
  return std::make_unique<GroupCollective>(*group, device);
}

}  // namespace hrssm::train
