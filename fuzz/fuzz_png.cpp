// PNG images through the project's libpng reader (io::read_png; distraction stills, tests).
#include "common/error.h"
#include "fuzz_util.h"
#include "io/image.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = hrssm::fuzz::write_scratch(data, size, "input.png");
  try {
    (void)hrssm::io::read_png(path);
  } catch (const hrssm::UsageError&) {
  }
  return 0;
}
