#pragma once
// A zero-initialised array of 64-bit integers whose memory the kernel supplies only where it is
// written: an anonymous private mapping, whose pages all read as zero and take physical memory
// (resident set) on their first write.
//
// Why: the cross sums of the contact accumulation (neighbours.hpp, docs/dem.md section 3) are
// indexed by particle, but only the particles a lower thread's rows name, a layer of cells
// above each block boundary, are ever written. As a std::vector the array (48 B per particle)
// is resident in full; here a 2-thread run of the 100k cell keeps about one cell layer of it.
#include <cstddef>
#include <cstdint>

namespace segmix::dem {

class LazyZeroArray {
 public:
  LazyZeroArray() = default;
  ~LazyZeroArray();
  /// A deep copy that writes only the source's pages holding a nonzero value.
  LazyZeroArray(const LazyZeroArray& other);
  LazyZeroArray& operator=(const LazyZeroArray& other);
  LazyZeroArray(LazyZeroArray&& other) noexcept;
  LazyZeroArray& operator=(LazyZeroArray&& other) noexcept;

  /// n zeros, in a fresh mapping (the previous one released); throws std::bad_alloc if the
  /// kernel refuses the mapping.
  void assign_zeros(std::size_t n);

  std::int64_t* data() { return data_; }
  const std::int64_t* data() const { return data_; }
  std::size_t size() const { return size_; }
  std::int64_t operator[](std::size_t k) const { return data_[k]; }
  /// Bytes mapped (an upper bound of what is resident).
  std::size_t mapped_bytes() const { return size_ * sizeof(std::int64_t); }

 private:
  void release();
  std::int64_t* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace segmix::dem
