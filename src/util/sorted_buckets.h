// Pairs (key, value) grouped by key, each group sorted: a counting pass and a sort of each small
// group, in place of one sort of all the pairs. For a mesh's edges by vertex that is linear in
// the edges and some five times faster than sorting them whole, and the same order.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "cubist/error.h"

namespace cubist {

template <class Value>
struct SortedBuckets {
  std::vector<std::size_t> offsets;  // key k's values at [offsets[k], offsets[k+1])
  std::vector<Value> values;
};

// `pairs(add)` calls add(key, value) for every pair, keys in [0, key_count); it is called twice
// (to count, then to place) and must give the same pairs both times. Each key's values come out
// in increasing order (operator<), so the whole is sorted as std::sort would sort the pairs.
template <class Value, class Pairs>
SortedBuckets<Value> sorted_buckets(int key_count, Pairs&& pairs) {
  SortedBuckets<Value> out;
  out.offsets.assign(static_cast<std::size_t>(key_count) + 1, 0);
  pairs([&](int key, const Value&) {
    check(key >= 0 && key < key_count, "sorted_buckets: a key out of range");
    ++out.offsets[static_cast<std::size_t>(key) + 1];
  });
  for (int k = 0; k < key_count; ++k) out.offsets[k + 1] += out.offsets[k];
  out.values.resize(out.offsets.back());
  std::vector<std::size_t> next(out.offsets.begin(), out.offsets.end() - 1);
  pairs([&](int key, const Value& value) { out.values[next[static_cast<std::size_t>(key)]++] = value; });
#pragma omp parallel for schedule(dynamic, 4096) if (key_count > 20000)
  for (int k = 0; k < key_count; ++k)
    std::sort(out.values.begin() + static_cast<std::ptrdiff_t>(out.offsets[k]),
              out.values.begin() + static_cast<std::ptrdiff_t>(out.offsets[k + 1]));
  return out;
}

}  // namespace cubist
