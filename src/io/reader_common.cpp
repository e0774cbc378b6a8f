#include "reader_common.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "slitmap/util/error.h"

namespace slitmap {
namespace readers {

std::string fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  std::string buf(size_t(std::max<std::streamoff>(0, in.tellg())), '\0');
  in.seekg(0);
  if (!in.read(buf.data(), std::streamsize(buf.size()))) throw InputError(fileMessage(path, "read failed"));
  return buf;
}

namespace text {
const char* skipSpace(const char* p, const char* e) {
  while (p < e && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
  return p;
}
const char* tokenEnd(const char* p, const char* e) {
  while (p < e && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n') ++p;
  return p;
}
// Parses up to `max` numbers; returns how many. Non-numbers stop the parse (count < wanted).
int numbers(const char*& p, const char* e, double* out, int max) {
  int n = 0;
  while (n < max) {
    p = skipSpace(p, e);
    if (p >= e || *p == '\n' || *p == '#') break;
    const char* q = p;
    if (*q == '+') ++q;
    auto r = std::from_chars(q, tokenEnd(q, e), out[n]);
    if (r.ec != std::errc() || (r.ptr < e && *r.ptr != ' ' && *r.ptr != '\t' && *r.ptr != '\r' && *r.ptr != '\n')) return -1;
    p = r.ptr;
    ++n;
  }
  return n;
}
}  // namespace text
// A count or index read as a double (PLY lists of any type, OFF's text), as text for an error
// message without converting values no integer type holds.
std::string countText(double x) {
  if (std::abs(x) < 1e15 && x == std::floor(x)) return std::to_string((long long)x);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

void checkFaceLimit(const std::string& path, double faces, long max_faces) {
  if (max_faces > 0 && faces > double(max_faces))
    throw InputError(fileMessage(path, countText(faces) + " faces exceed --max-faces " + std::to_string(max_faces)));
}

}  // namespace readers
}  // namespace slitmap
