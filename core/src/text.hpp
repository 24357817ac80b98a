#pragma once
// Text helpers shared by the readers and the error messages of the core library.

#include <cctype>
#include <sstream>
#include <string>

namespace knitsim::detail {

//! A number as error messages quote it: the shortest form the stream gives (6 significant digits).
inline std::string numberText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

//! A name as the option readers compare it: lower case, with '_' and ' ' read as '-', so
//! "Single_Jersey", "single jersey" and "single-jersey" are one name.
inline std::string normalisedName(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '_' || c == ' ') out.push_back('-');
    else out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  }
  return out;
}

}  // namespace knitsim::detail
