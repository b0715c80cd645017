// Skipping what a media-free build cannot do. With -DHRSSM_MEDIA=OFF (tests/CMakeLists.txt
// defines HRSSM_NO_MEDIA) the build has no FFmpeg (video files, and media decoding of stills),
// no cairo (plots) and no OSMesa; a test that needs one of them starts with
// HRSSM_SKIP_WITHOUT_MEDIA(), which reports it skipped there and does nothing otherwise.
#pragma once

#include <gtest/gtest.h>

#ifdef HRSSM_NO_MEDIA
#define HRSSM_SKIP_WITHOUT_MEDIA() \
  GTEST_SKIP() << "this build has no video/plot support (built with -DHRSSM_MEDIA=OFF)"
#else
#define HRSSM_SKIP_WITHOUT_MEDIA() static_cast<void>(0)
#endif
