// Files written whole or not at all.
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace cubist {

// Writes `contents` to a file with no name in `path`'s folder (O_TMPFILE) and links it into place,
// so that `path` is either untouched or complete and an interrupt, a SIGKILL or a full disk leaves
// nothing behind. Where the file system has no O_TMPFILE, a hidden temporary file is renamed
// over `path` instead. Throws InputError naming the path when it cannot ("file too large" when
// the file size limit is reached and SIGXFSZ is ignored). Installs no signal handlers: a program
// that wants the fallback's temporary file removed on a signal calls remove_pending_output from
// its own handler.
void write_file_atomically(const std::string& path, const std::string& contents);

// Removes the temporary file of a write in progress, if one has a name now. Async-signal-safe.
void remove_pending_output();

// Receives a file's contents piece by piece.
using ContentSink = std::function<void(std::string_view)>;

// The same for contents that `produce` hands to its sink in pieces, each written as it comes, so
// that a large file is never held whole. A throw from `produce` leaves `path` untouched.
void write_file_atomically(const std::string& path, const std::function<void(const ContentSink&)>& produce);

// Text gathered for a ContentSink and handed on a megabyte at a time.
class PieceBuffer {
public:
  explicit PieceBuffer(const ContentSink& sink) : sink_(sink) { text.reserve(piece + 4096); }
  ~PieceBuffer() = default;
  PieceBuffer(const PieceBuffer&) = delete;
  PieceBuffer& operator=(const PieceBuffer&) = delete;

  std::string text;  // appended to by the writer; passed on by pass_on() once a piece is full
  void pass_on() {
    if (text.size() < piece) return;
    sink_(text);
    text.clear();
  }
  void finish() {
    if (!text.empty()) sink_(text);
    text.clear();
  }

private:
  static constexpr std::size_t piece = std::size_t{1} << 20;
  const ContentSink& sink_;
};

}  // namespace cubist
