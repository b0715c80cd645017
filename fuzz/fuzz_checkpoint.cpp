// A checkpoint's frame (common/checkpoint_frame.h: magic, format, CRC-32C, length) and a
// meta-like record inside it: the payload is read as the JSON `meta` string that
// train::load_checkpoint parses, with its RNG states restored as Driver::load_checkpoint does.
// (The torch zip archive between the two needs LibTorch; see docs/fuzzing.md.)
#include <nlohmann/json.hpp>

#include "common/checkpoint_frame.h"
#include "common/error.h"
#include "common/rng_json.h"
#include "fuzz_util.h"

namespace {

void read_meta(const std::string& payload) {
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(payload);
  } catch (const nlohmann::json::exception& e) {  // as load_checkpoint turns it into a UsageError
    return;
  }
  if (!meta.is_object()) return;
  for (const char* key : {"rng_driver", "rng_replay", "rng_world_model"}) {
    if (!meta.contains(key)) continue;
    hrssm::Rng rng(0);
    hrssm::rng_from_json(meta.at(key), rng);
    (void)rng.next_u64();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  bool legacy = false;
  try {
    // Inputs that start like a payload (a JSON object) get a valid frame, so that the meta
    // reader is reached without the fuzzer having to guess a CRC.
    std::string file = hrssm::fuzz::as_text(data, size);
    if (size > 0 && data[0] == '{') file = hrssm::checkpoint_frame_header(file) + file;
    read_meta(hrssm::checkpoint_frame_payload(file, "fuzz.ckpt", legacy));
  } catch (const hrssm::UsageError&) {
  }
  return 0;
}
