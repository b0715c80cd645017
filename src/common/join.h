// Lists in messages and tables: "a, b, c".
#pragma once

#include <string>
#include <vector>

namespace hrssm {

// The items with `separator` between them ("" for none).
inline std::string join(const std::vector<std::string>& items, const std::string& separator = ", ") {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) out += (i == 0 ? "" : separator) + items[i];
  return out;
}

}  // namespace hrssm
