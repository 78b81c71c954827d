#pragma once
// The module's result arrays: a large one on memory of its own, starting at a 2 MB boundary and
// advised for transparent huge pages, so that its first touch is a few huge-page faults instead
// of one fault a 4 KB page.
//
// Why: every call returns fresh arrays, and the first write to each page of fresh memory is a
// page fault. On the 2-core KVM machine of docs/benchmarks.md a 4 KB fault costs about 8 us, so
// the 7.2 MB of `covariance` on 10^5 points (1758 pages) took 14 ms to touch, four times the
// kernel's 3 ms; numpy's own allocator advises huge pages from 4 MB on, but its blocks are not
// aligned to 2 MB, so most of such an array still faults page by page. The same 7.2 MB at a 2 MB
// boundary with MADV_HUGEPAGE: 0.35-0.65 ms (a C++ loop writing a byte a page, fresh processes).
//
// When numpy frees the array (its base is a capsule that owns the mapping) the mapping goes to
// a small cache for the next result of its length (MappingCache), or is unmapped. Small arrays
// (under 512 KB) and other systems keep numpy's allocator.
#include <pybind11/numpy.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace tricept::python {

namespace pyb = pybind11;

/// A mapping of `length` bytes at `base` (both multiples of the 2 MB huge page).
struct ResultMapping {
  void* base = nullptr;
  std::size_t length = 0;
};

inline constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
/// From this size on a result array gets a mapping of its own, in whole huge pages: at most 2 MB
/// more than the array (a 7.2 MB array takes 8 MB, a 0.8 MB one 2 MB), as one huge page costs
/// less to touch than ten 4 KB pages here.
inline constexpr std::size_t kOwnMappingBytes = std::size_t{512} << 10;

constexpr std::size_t round_up(std::size_t n, std::size_t to) { return (n + to - 1) / to * to; }

#if defined(__linux__)
/// `length` bytes of fresh anonymous memory at a 2 MB boundary, advised for huge pages (advice
/// the kernel may ignore: THP "never", or none free); std::bad_alloc when there is no memory.
inline ResultMapping map_result(std::size_t length) {
  // Over-map by a huge page, then give back what lies before the boundary and after the end.
  const std::size_t mapped = length + kHugePageBytes;
  void* raw = mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const auto start = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = round_up(start, kHugePageBytes);
  if (aligned > start) munmap(raw, aligned - start);
  const std::uintptr_t end = aligned + length, mapped_end = start + mapped;
  if (mapped_end > end) munmap(reinterpret_cast<void*>(end), mapped_end - end);
  madvise(reinterpret_cast<void*>(aligned), length, MADV_HUGEPAGE);
  return {reinterpret_cast<void*>(aligned), length};
}
#endif

/// Mappings of freed results, kept for the next result of the same length: a fresh huge page is
/// zeroed by the kernel on its first touch (`clear_page_erms` was 15 % of a loop of `uncertainty`
/// calls on 10^5 points, 24 MB of results a call), a kept one is not. At most kCachedBytes are
/// kept, the oldest unmapped first; the cache is never destroyed (numpy may free arrays during
/// the interpreter's exit, after static destructors).
class MappingCache {
 public:
  static constexpr std::size_t kCachedBytes = std::size_t{32} << 20;
  static MappingCache& instance() {
    static MappingCache* cache = new MappingCache;
    return *cache;
  }
  /// A kept mapping of exactly `length` bytes, the most recent, or a new one.
  ResultMapping take(std::size_t length) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      for (std::size_t k = kept_.size(); k-- > 0;)
        if (kept_[k].length == length) {
          const ResultMapping m = kept_[k];
          kept_.erase(kept_.begin() + static_cast<std::ptrdiff_t>(k));
          bytes_ -= length;
          return m;
        }
    }
    return map_result(length);
  }
  /// Keeps `m` for a later result, or unmaps it (and whatever is oldest beyond the bound).
  void give(const ResultMapping& m) {
    std::vector<ResultMapping> evicted;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (m.length > kCachedBytes) {
        evicted.push_back(m);
      } else {
        kept_.push_back(m);
        bytes_ += m.length;
        while (bytes_ > kCachedBytes) {
          evicted.push_back(kept_.front());
          bytes_ -= kept_.front().length;
          kept_.erase(kept_.begin());
        }
      }
    }
    for (const ResultMapping& e : evicted) munmap(e.base, e.length);
  }

 private:
  std::mutex mutex_;
  std::vector<ResultMapping> kept_;  ///< the oldest first
  std::size_t bytes_ = 0;
};

/// A new, uninitialised C-order array of `shape`; from 512 KB on (Linux) on a mapping of its own
/// (above, kept in MappingCache when numpy frees the array).
template <class T>
pyb::array_t<T> new_result_array(const std::vector<pyb::ssize_t>& shape) {
#if defined(__linux__)
  std::size_t count = 1;
  for (const pyb::ssize_t d : shape) count *= static_cast<std::size_t>(d);
  const std::size_t bytes = count * sizeof(T);
  if (bytes >= kOwnMappingBytes) {
    const ResultMapping m = MappingCache::instance().take(round_up(bytes, kHugePageBytes));
    pyb::capsule owner;
    try {
      auto held = std::make_unique<ResultMapping>(m);
      owner = pyb::capsule(held.get(), [](void* p) {
        const auto* mapping = static_cast<const ResultMapping*>(p);
        MappingCache::instance().give(*mapping);
        delete mapping;
      });
      held.release();  // the capsule's now
    } catch (...) {
      MappingCache::instance().give(m);
      throw;
    }
    return pyb::array_t<T>(shape, static_cast<T*>(m.base), owner);
  }
#endif
  return pyb::array_t<T>(shape);
}

}  // namespace tricept::python
