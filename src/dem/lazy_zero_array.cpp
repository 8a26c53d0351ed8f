// LazyZeroArray (lazy_zero_array.hpp): an anonymous private mapping, zero pages until written.
#include "segmix/dem/lazy_zero_array.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <new>
#include <utility>

namespace segmix::dem {

LazyZeroArray::~LazyZeroArray() { release(); }

void LazyZeroArray::release() {
  if (data_ != nullptr) munmap(data_, mapped_bytes());
  data_ = nullptr;
  size_ = 0;
}

void LazyZeroArray::assign_zeros(std::size_t n) {
  release();
  if (n == 0) return;
  void* p = mmap(nullptr, n * sizeof(std::int64_t), PROT_READ | PROT_WRITE,
                 MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  data_ = static_cast<std::int64_t*>(p);
  size_ = n;
}

LazyZeroArray::LazyZeroArray(const LazyZeroArray& other) { *this = other; }

LazyZeroArray& LazyZeroArray::operator=(const LazyZeroArray& other) {
  if (this == &other) return *this;
  assign_zeros(other.size_);
  // page by page, and only the pages with a nonzero value: the copy stays as sparse as the
  // original (reading an untouched page of the source maps no memory either)
  const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE)) / sizeof(std::int64_t);
  for (std::size_t b = 0; b < size_; b += page) {
    const std::size_t e = std::min(size_, b + page);
    if (std::any_of(other.data_ + b, other.data_ + e, [](std::int64_t v) { return v != 0; }))
      std::memcpy(data_ + b, other.data_ + b, (e - b) * sizeof(std::int64_t));
  }
  return *this;
}

LazyZeroArray::LazyZeroArray(LazyZeroArray&& other) noexcept
    : data_(std::exchange(other.data_, nullptr)), size_(std::exchange(other.size_, 0)) {}

LazyZeroArray& LazyZeroArray::operator=(LazyZeroArray&& other) noexcept {
  if (this != &other) {
    release();
    data_ = std::exchange(other.data_, nullptr);
    size_ = std::exchange(other.size_, 0);
  }
  return *this;
}

}  // namespace segmix::dem
