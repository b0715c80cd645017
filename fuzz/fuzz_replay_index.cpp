// A replay's index.json (replay::parse_replay_index, which Replay::load trusts once it returns).
// The replay layer needs LibTorch; its index checks do not, so this harness compiles
// src/replay/replay_index.cpp on its own. On top of "no crash", it checks that an accepted index
// really has the properties Replay::load relies on.
#include <cstdlib>
#include <set>

#include "common/error.h"
#include "fuzz_util.h"
#include "replay/replay_index.h"

namespace {

using namespace hrssm::replay;

// Small options, so that an accepted chunk's allocation stays small too.
const IndexExpect kExpect{2, 2, 3, 2, /*chunk_steps=*/3, /*capacity=*/1000};

void check_accepted(const ReplayIndex& index) {
  std::set<size_t> ids;
  for (const IndexChunk& c : index.chunks) {
    if (!ids.insert(c.id).second || c.used < 0 || c.used > c.capacity || c.capacity > kExpect.capacity) std::abort();
  }
  for (const IndexEpisode& ep : index.episodes) {
    int64_t total = 0;
    for (const IndexSpan& s : ep.spans) {
      if (!ids.count(static_cast<size_t>(s.chunk)) || s.begin < 0 || s.count < 1) std::abort();
      total += s.count;
    }
    if (total != ep.length) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    check_accepted(parse_replay_index(hrssm::fuzz::as_text(data, size), kExpect, "fuzz-replay"));
  } catch (const hrssm::UsageError&) {
  }
  return 0;
}
