// The command line the acting benchmarks share (bench_policy_act, bench_act_parts):
// [presets=small,paper] [agent=hrssm] [steps=300] [threads=1] [batch=1].
#pragma once

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

struct ActArgs {
  std::vector<std::string> presets;
  std::string agent = "hrssm";
  int steps = 300, threads = 1, batch = 1;
};

// Exits with status 2 and the usage line when a count is below 1.
inline ActArgs parse_act_args(int argc, char** argv) {
  ActArgs a;
  std::stringstream in(argc > 1 ? argv[1] : "small,paper");
  for (std::string item; std::getline(in, item, ',');) a.presets.push_back(item);
  if (argc > 2) a.agent = argv[2];
  if (argc > 3) a.steps = std::atoi(argv[3]);
  if (argc > 4) a.threads = std::atoi(argv[4]);
  if (argc > 5) a.batch = std::atoi(argv[5]);
  if (a.steps < 1 || a.threads < 1 || a.batch < 1) {
    std::fprintf(stderr, "usage: %s [presets=small,paper] [agent=hrssm] [steps>=1] [threads>=1] [batch>=1]\n", argv[0]);
    std::exit(2);
  }
  return a;
}
