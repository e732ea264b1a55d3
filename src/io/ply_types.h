// The PLY scalar types and byte order, shared by the reader and the writer. Internal.
#pragma once

#include <bit>
#include <string>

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

}  // namespace cubist::ply
