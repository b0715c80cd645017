#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <vector>

#include "world/gru.h"

using namespace hrssm::world;

namespace {

double sigmoid(double v) { return 1.0 / (1.0 + std::exp(-v)); }

}  // namespace

// h' from the spec's equations, written out element by element in double precision.
TEST(LayerNormGRUCell, MatchesManualEquations) {
  torch::manual_seed(0);
  const int64_t in = 2, hid = 3;
  LayerNormGRUCell cell(in, hid);
  {
    torch::NoGradGuard ng;
    cell->norm->weight.copy_(torch::tensor({1.0, 0.5, 2.0, 1.5, 0.7, 1.0, 0.9, 1.1, 1.3}));
    cell->norm->bias.copy_(torch::tensor({0.1, -0.2, 0.0, 0.3, 0.0, -0.1, 0.2, 0.0, 0.05}));
  }
  const auto x = torch::tensor({{0.4f, -1.2f}});
  const auto h = torch::tensor({{0.3f, -0.5f, 0.9f}});
  const auto out = cell(x, h);

  const auto W = cell->linear->weight.to(torch::kFloat64);
  const std::vector<double> v = {0.4, -1.2, 0.3, -0.5, 0.9};  // cat(x, h)
  std::vector<double> parts(3 * hid);
  for (int64_t i = 0; i < 3 * hid; ++i) {
    double s = 0;
    for (int64_t j = 0; j < in + hid; ++j) s += W[i][j].item<double>() * v[j];
    parts[i] = s;
  }
  double mean = 0, var = 0;
  for (double p : parts) mean += p / parts.size();
  for (double p : parts) var += (p - mean) * (p - mean) / parts.size();
  for (int64_t i = 0; i < 3 * hid; ++i) {
    parts[i] = (parts[i] - mean) / std::sqrt(var + 1e-3) * cell->norm->weight[i].item<double>() +
               cell->norm->bias[i].item<double>();
  }
  for (int64_t k = 0; k < hid; ++k) {
    const double r = sigmoid(parts[k]);
    const double c = std::tanh(r * parts[hid + k]);
    const double u = sigmoid(parts[2 * hid + k] - 1.0);
    const double expected = u * c + (1 - u) * v[in + k];
    EXPECT_NEAR(out[0][k].item<float>(), expected, 1e-5) << "unit " << k;
  }
}

TEST(LayerNormGRUCell, ParameterCountAtPaperSize) {
  LayerNormGRUCell cell(512, 512);
  int64_t n = 0;
  for (const auto& p : cell->parameters()) n += p.numel();
  EXPECT_EQ(n, 1575936);
  EXPECT_FALSE(cell->linear->bias.defined());
}
