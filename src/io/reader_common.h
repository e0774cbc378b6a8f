// What the mesh readers share (private to src/io): the file in memory, the tokenizer of the
// text formats, counts as text for messages, the --max-faces check.
#pragma once

#include <string>

namespace slitmap {
namespace readers {

// The whole file in memory (the text readers parse it in one pass).
std::string fileBytes(const std::string& path);

namespace text {
// Skips blanks (not newlines); the end of a token; parses up to `max` numbers of the line and
// returns how many (-1 for a malformed number).
const char* skipSpace(const char* p, const char* e);
const char* tokenEnd(const char* p, const char* e);
int numbers(const char*& p, const char* e, double* out, int max);
}  // namespace text

// A count or index read as a double, as text for an error message.
std::string countText(double x);

// --max-faces: refused before anything is allocated for them where the file states its count.
void checkFaceLimit(const std::string& path, double faces, long max_faces);

}  // namespace readers
}  // namespace slitmap
