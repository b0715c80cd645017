// The version of hrssm: the one place it is written. CMakeLists.txt reads HRSSM_VERSION_* from
// this file for project(VERSION) and hrssmConfigVersion.cmake, `hrssm --version` prints
// HRSSM_VERSION_STRING, and tests/cli/version_test.cpp checks CHANGELOG.md and CITATION.cff
// name the same version.
#pragma once

#define HRSSM_VERSION_MAJOR 0
#define HRSSM_VERSION_MINOR 1
#define HRSSM_VERSION_PATCH 0

#define HRSSM_VERSION_TEXT_(x) #x
#define HRSSM_VERSION_JOIN_(a, b, c) HRSSM_VERSION_TEXT_(a) "." HRSSM_VERSION_TEXT_(b) "." HRSSM_VERSION_TEXT_(c)
// "MAJOR.MINOR.PATCH" as a string literal.
#define HRSSM_VERSION_STRING HRSSM_VERSION_JOIN_(HRSSM_VERSION_MAJOR, HRSSM_VERSION_MINOR, HRSSM_VERSION_PATCH)

namespace hrssm {

// "MAJOR.MINOR.PATCH".
const char* version();

// The newest exported-policy file format this library reads (and the one `hrssm export`
// writes). load_policy refuses files of a newer format.
inline constexpr int kPolicyFormat = 1;

}  // namespace hrssm
