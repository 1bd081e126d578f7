#pragma once
// tearlab::io — 64-bit FNV-1a (offset basis 14695981039346656037, prime 1099511628211), the hash
// of the checkpoint files of both solvers (scenario hash, reference fingerprints, checksums), and
// the section tags of those files.

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <type_traits>

namespace tearlab::io {

/// Incremental FNV-1a 64: add() bytes in order, read h.
struct Fnv1a64 {
  std::uint64_t h = 14695981039346656037ull;
  void add(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    std::uint64_t x = h;
    for (std::size_t k = 0; k < n; ++k) x = (x ^ b[k]) * 1099511628211ull;
    h = x;
  }
  template <class T>
  void add_pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    add(&v, sizeof v);
  }
};

/// A four-character section tag of a binary file as a little-endian u32 ("MODL" -> 'M' | 'O' << 8 ...).
constexpr std::uint32_t four_cc(const char (&t)[5]) {
  return static_cast<std::uint32_t>(static_cast<unsigned char>(t[0])) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(t[1])) << 8) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(t[2])) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(t[3])) << 24);
}

/// Byte-order mark of the checkpoint files: read back as 0x01020304 on a machine of the writer's order.
inline constexpr std::uint32_t kByteOrderMark = 0x01020304u;

inline std::uint64_t fnv1a64(std::string_view bytes) {
  Fnv1a64 f;
  f.add(bytes.data(), bytes.size());
  return f.h;
}

}  // namespace tearlab::io
