// .npy files (io::read_npy).
#include "common/error.h"
#include "fuzz_util.h"
#include "io/npy.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = hrssm::fuzz::write_scratch(data, size, "input.npy");
  try {
    (void)hrssm::io::read_npy(path);
  } catch (const hrssm::UsageError&) {
  }
  return 0;
}
