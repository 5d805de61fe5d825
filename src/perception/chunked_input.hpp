#pragma once
// Internal: a fixed-size read buffer over an istream that tracks the file offset of its bytes.
#include <cstdint>
#include <cstring>
#include <istream>
#include <memory>
#include <vector>

namespace imacatch::perception::detail {

class ChunkedInput {
public:
  ChunkedInput(std::unique_ptr<std::istream> in, std::uint64_t start_offset, std::size_t capacity = 1u << 20)
      : in_(std::move(in)), buf_(capacity), file_offset_(start_offset) {}

  const char* data() const noexcept { return buf_.data() + pos_; }
  std::size_t size() const noexcept { return end_ - pos_; }
  std::uint64_t offset() const noexcept { return file_offset_ + pos_; }  // file offset of data()
  void consume(std::size_t n) noexcept { pos_ += n; }
  bool eof() const noexcept { return eof_; }

  // Moves the unread tail to the front and reads more. Returns false when nothing new arrived.
  bool refill() {
    if (eof_) return false;
    const std::size_t tail = end_ - pos_;
    if (pos_ > 0) {
      std::memmove(buf_.data(), buf_.data() + pos_, tail);
      file_offset_ += pos_;
      pos_ = 0;
      end_ = tail;
    }
    if (end_ == buf_.size()) return false;  // caller's token does not fit: its own error
    const std::streamsize got = in_->rdbuf()->sgetn(buf_.data() + end_, static_cast<std::streamsize>(buf_.size() - end_));
    if (got <= 0) {
      eof_ = true;
      return false;
    }
    end_ += static_cast<std::size_t>(got);
    return true;
  }

private:
  std::unique_ptr<std::istream> in_;
  std::vector<char> buf_;
  std::size_t pos_ = 0;
  std::size_t end_ = 0;
  std::uint64_t file_offset_ = 0;
  bool eof_ = false;
};

}  // namespace imacatch::perception::detail
