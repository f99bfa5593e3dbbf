// A streaming XXH3-64 hash over several arrays and values: content hashes of
// brick grids, environment maps and brick cache files (one implementation).
#pragma once
#include <xxhash.h>

#include <cstdint>
#include <string>
#include <vector>

#include <fmt/format.h>

namespace ember {

class Hasher {
 public:
  Hasher() : state_(XXH3_createState()) { XXH3_64bits_reset(state_); }
  ~Hasher() { XXH3_freeState(state_); }
  Hasher(const Hasher&) = delete;
  Hasher& operator=(const Hasher&) = delete;
  template <class T>
  void add(const std::vector<T>& v) { addBytes(v.data(), v.size() * sizeof(T)); }
  template <class T>
  void addValue(const T& v) { addBytes(&v, sizeof(T)); }
  void addBytes(const void* p, size_t n) { XXH3_64bits_update(state_, p, n); }
  uint64_t digest() const { return XXH3_64bits_digest(state_); }
  std::string hex() const { return fmt::format("{:016x}", digest()); }

 private:
  XXH3_state_t* state_;
};

// 64-bit content hash (XXH3) of bytes, as 16 hex digits.
inline std::string contentHash(const void* data, size_t bytes) { return fmt::format("{:016x}", XXH3_64bits(data, bytes)); }

}  // namespace ember
