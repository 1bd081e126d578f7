#pragma once
// tearlab::io — 64-bit FNV-1a (offset basis 14695981039346656037, prime 1099511628211), the hash
// of the checkpoint files of both solvers (scenario hash, reference fingerprints, checksums).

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

inline std::uint64_t fnv1a64(std::string_view bytes) {
  Fnv1a64 f;
  f.add(bytes.data(), bytes.size());
  return f.h;
}

}  // namespace tearlab::io
