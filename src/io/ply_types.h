// The PLY scalar types and byte order, shared by the reader and the writer. Internal.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "io/ply_io.h"

namespace cubist::ply {

struct ScalarType {
  const char* name;
  const char* alias;
  int bytes;
  bool integer;
  double lowest, highest;  // what the type holds, so that what is read can be written back
};
inline constexpr ScalarType kTypes[] = {
    {"char", "int8", 1, true, -128.0, 127.0},
    {"uchar", "uint8", 1, true, 0.0, 255.0},
    {"short", "int16", 2, true, -32768.0, 32767.0},
    {"ushort", "uint16", 2, true, 0.0, 65535.0},
    {"int", "int32", 4, true, -2147483648.0, 2147483647.0},
    {"uint", "uint32", 4, true, 0.0, 4294967295.0},
    {"float", "float32", 4, false, -3.4028234663852886e38, 3.4028234663852886e38},
    {"double", "float64", 8, false, -1.7976931348623157e308, 1.7976931348623157e308}};

inline constexpr int kDouble = 7;
static_assert(kTypes[kDouble].bytes == 8 && !kTypes[kDouble].integer);

inline int type_index(const std::string& name) {
  for (int t = 0; t < 8; ++t)
    if (name == kTypes[t].name || name == kTypes[t].alias) return t;
  return -1;
}

static_assert(std::endian::native == std::endian::little, "binary PLY I/O assumes a little-endian host");

// A big-endian value's bytes in this (little-endian) host's order.
inline const char* host_order(const char* p, int bytes, bool big_endian, char* scratch) {
  if (!big_endian || bytes == 1) return p;
  for (int k = 0; k < bytes; ++k) scratch[k] = p[bytes - 1 - k];
  return scratch;
}

// The type a value of `type` is kept in (PlyElement::values): its own, but for a floating-point
// value in an ASCII file a double: its text may hold more digits than its type, and is written
// back so.
inline int stored_type(const PlyData& data, int type) {
  return data.binary || kTypes[type].integer ? type : kDouble;
}

// Whether vertex property k is one that is written anew (the positions, and the normals where
// all three are there): the vertex element keeps no values for those.
inline bool rewritten(const PlyData& data, int k) {
  const bool normals = data.nx >= 0 && data.ny >= 0 && data.nz >= 0;
  return k == data.x || k == data.y || k == data.z ||
         (normals && (k == data.nx || k == data.ny || k == data.nz));
}

// f(T{}) for the C++ type T of PLY type `type` (kTypes' order): the one place that maps the two.
template <class F>
decltype(auto) with_scalar_type(int type, F&& f) {
  switch (type) {
    case 0:
      return f(std::int8_t{});
    case 1:
      return f(std::uint8_t{});
    case 2:
      return f(std::int16_t{});
    case 3:
      return f(std::uint16_t{});
    case 4:
      return f(std::int32_t{});
    case 5:
      return f(std::uint32_t{});
    case 6:
      return f(float{});
    default:
      return f(double{});
  }
}

// The value of `type` at p, in this host's byte order.
inline double load_scalar(const unsigned char* p, int type) {
  return with_scalar_type(type, [p](auto x) {
    std::memcpy(&x, p, sizeof x);
    return static_cast<double>(x);
  });
}

// v, which `type` holds exactly, as `type`'s kTypes[type].bytes bytes in this host's order.
inline void scalar_bytes(double v, int type, char* out) {
  with_scalar_type(type, [v, out](auto x) {
    x = static_cast<decltype(x)>(v);
    std::memcpy(out, &x, sizeof x);
  });
}

// The same appended to `out`.
inline void append_scalar(std::vector<unsigned char>& out, double v, int type) {
  char bytes[8];
  scalar_bytes(v, type, bytes);
  out.insert(out.end(), bytes, bytes + kTypes[type].bytes);
}

}  // namespace cubist::ply

namespace cubist {

// An element's kept values (PlyElement::values), read in file order.
class PlyValues {
public:
  PlyValues(const PlyData& data, const PlyElement& element) : data_(data), at_(element.values.data()) {}
  // The next value, of the type the header gives it.
  double next(int type) {
    const int stored = ply::stored_type(data_, type);
    const double v = ply::load_scalar(at_, stored);
    at_ += ply::kTypes[stored].bytes;
    return v;
  }
  void skip(int type, size_t count) {
    at_ += count * static_cast<size_t>(ply::kTypes[ply::stored_type(data_, type)].bytes);
  }

private:
  const PlyData& data_;
  const unsigned char* at_;
};

}  // namespace cubist
