// The version of the hrssm library (CMake reads HRSSM_VERSION_* from this file for
// hrssmConfigVersion.cmake, so this is the one place to change it).
#pragma once

#define HRSSM_VERSION_MAJOR 0
#define HRSSM_VERSION_MINOR 1
#define HRSSM_VERSION_PATCH 0

namespace hrssm {

// "MAJOR.MINOR.PATCH".
const char* version();

// The newest exported-policy file format this library reads (and the one `hrssm export`
// writes). load_policy refuses files of a newer format.
inline constexpr int kPolicyFormat = 1;

}  // namespace hrssm
