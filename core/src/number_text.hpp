#pragma once
// A number as error messages quote it: the shortest form the stream gives (6 significant digits).

#include <sstream>
#include <string>

namespace knitsim::detail {

inline std::string numberText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace knitsim::detail
