#include "meshing/types.hpp"

#include <algorithm>
#include <cctype>

namespace tearlab::meshing {

const char* edge_bit_name(std::uint8_t bit) {
  switch (bit) {
    case edge::X0: return "x0";
    case edge::X1: return "x1";
    case edge::Y0: return "y0";
    case edge::Y1: return "y1";
    case edge::NOTCH: return "notch";
    case edge::OTHER: return "other";
    default: return "";
  }
}

std::uint8_t edge_bit_from_name(const std::string& name) {
  std::string s = name;
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (std::uint8_t b : {edge::X0, edge::X1, edge::Y0, edge::Y1, edge::NOTCH, edge::OTHER})
    if (s == edge_bit_name(b)) return b;
  return 0;
}

}  // namespace tearlab::meshing
