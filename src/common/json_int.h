// Integers from JSON files a user may have edited (or a disk may have damaged).
//
// nlohmann's get<int64_t>() casts a float without a range check (undefined behaviour for 1e300)
// and get<uint64_t>() wraps a negative number; these return nullopt instead, so that each reader
// can refuse the value with its own message.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>

namespace hrssm {

// An integer, or a float with an integral value ("step": 1000.0), that fits int64_t.
std::optional<int64_t> json_to_int64(const nlohmann::json& v);
// A non-negative integer that fits uint64_t.
std::optional<uint64_t> json_to_uint64(const nlohmann::json& v);

}  // namespace hrssm
