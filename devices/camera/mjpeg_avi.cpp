#include "devices/camera/mjpeg_avi.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <opencv2/videoio.hpp>  // The CAP_PROP_ constants only.

namespace idog::devices::camera {
namespace {

// At most this many chunks that are not frames (an index piece, padding) before the next
// frame: past it the file is taken to hold no more frames.
constexpr int kMaxChunksBetweenFrames = 4096;
// At most this many chunks in the headers before the frames start.
constexpr int kMaxHeaderChunks = 4096;

std::uint32_t U32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

bool Is(const std::uint8_t* p, const char* four) { return std::memcmp(p, four, 4) == 0; }

bool IsMjpeg(const std::uint8_t* p) {
  char c[4];
  for (int i = 0; i < 4; ++i)
    c[i] = static_cast<char>(p[i] >= 'a' && p[i] <= 'z' ? p[i] - 32 : p[i]);
  return std::memcmp(c, "MJPG", 4) == 0;
}

std::string Printable(const std::uint8_t* p) {
  std::string s;
  for (int i = 0; i < 4; ++i) s += (p[i] >= 32 && p[i] < 127) ? static_cast<char>(p[i]) : '?';
  return s;
}

// A chunk's end, its size padded to even and bounded by its parent's end.
std::uint64_t ChunkEnd(std::uint64_t offset, std::uint32_t size, std::uint64_t parent_end) {
  const std::uint64_t end = offset + 8 + size + (size & 1u);
  return end < parent_end ? end : parent_end;
}

}  // namespace

std::unique_ptr<MjpegAviReader> MjpegAviReader::Open(const std::string& path, std::string* error) {
  std::unique_ptr<MjpegAviReader> r(new MjpegAviReader());
  r->fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (r->fd_ < 0) {
    if (error) *error = "cannot open " + path + ": " + std::strerror(errno);
    return nullptr;
  }
  struct stat st {};
  if (::fstat(r->fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    if (error) *error = path + " is not a file";
    return nullptr;
  }
  r->file_size_ = static_cast<std::uint64_t>(st.st_size);
  std::string why;
  if (!r->ParseHeaders(&why)) {
    if (error) *error = path + ": " + why;
    return nullptr;
  }
  return r;
}

MjpegAviReader::~MjpegAviReader() { Release(); }

void MjpegAviReader::Release() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool MjpegAviReader::ReadAt(std::uint64_t offset, void* out, std::size_t n) const {
  if (fd_ < 0 || offset > file_size_ || n > file_size_ - offset) return false;
  auto* p = static_cast<std::uint8_t*>(out);
  while (n > 0) {
    const ssize_t got = ::pread(fd_, p, n, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    p += got;
    n -= static_cast<std::size_t>(got);
    offset += static_cast<std::uint64_t>(got);
  }
  return true;
}

bool MjpegAviReader::ParseHeaders(std::string* error) {
  std::uint8_t h[12];
  if (!ReadAt(0, h, 12) || !Is(h, "RIFF") || !Is(h + 8, "AVI ")) {
    *error = "not an AVI file";
    return false;
  }
  // A size of 0 is a recording that was never closed (its writer fills the sizes in last).
  const std::uint64_t riff_end = U32(h + 4) == 0 ? file_size_ : ChunkEnd(0, U32(h + 4), file_size_);
  int streams = 0, chunks = 0;
  std::uint64_t off = 12;
  while (off + 8 <= riff_end && first_movi_ == 0) {
    if (++chunks > kMaxHeaderChunks) break;
    if (!ReadAt(off, h, 12 <= riff_end - off ? 12 : 8)) break;
    std::uint64_t end = ChunkEnd(off, U32(h + 4), riff_end);
    if (Is(h, "LIST") && U32(h + 4) == 0 && off + 12 <= riff_end) end = riff_end;  // Not closed.
    if (Is(h, "LIST") && end - off >= 12 && Is(h + 8, "hdrl")) {
      // The header list: the main header, then one stream list per stream.
      std::uint64_t in = off + 12;
      while (in + 8 <= end) {
        if (++chunks > kMaxHeaderChunks) break;
        std::uint8_t c[12];
        if (!ReadAt(in, c, 12 <= end - in ? 12 : 8)) break;
        const std::uint64_t c_end = ChunkEnd(in, U32(c + 4), end);
        if (Is(c, "LIST") && c_end - in >= 12 && Is(c + 8, "strl")) {
          if (!ParseStreamList(in + 12, c_end, streams++, error)) return false;
        } else if (Is(c, "avih") && c_end - in >= 8 + 40) {
          std::uint8_t a[40];
          if (ReadAt(in + 8, a, sizeof a)) {
            if (fps_ <= 0 && U32(a) > 0) fps_ = 1e6 / U32(a);  // Microseconds a frame.
            if (frame_count_ == 0) frame_count_ = U32(a + 16);
          }
        }
        in = c_end;
      }
    } else if (Is(h, "LIST") && end - off >= 12 && Is(h + 8, "movi")) {
      first_movi_ = off + 12;
      first_movi_end_ = end;
    }
    off = end;
  }
  if (!have_video_) {
    if (error->empty()) *error = "no video stream";
    return false;
  }
  if (first_movi_ == 0) {
    *error = "no frames (no movi list)";
    return false;
  }
  if (!(fps_ > 0 && fps_ <= 1000)) fps_ = 0;
  pos_ = first_movi_;
  movi_end_ = first_movi_end_;
  riff_end_ = first_riff_end_ = riff_end;
  return true;
}

bool MjpegAviReader::ParseStreamList(std::uint64_t begin, std::uint64_t end, int stream,
                                     std::string* error) {
  std::uint8_t strh[36] = {};
  std::uint8_t strf[20] = {};
  bool have_strh = false, have_strf = false;
  for (std::uint64_t in = begin; in + 8 <= end;) {
    std::uint8_t c[8];
    if (!ReadAt(in, c, 8)) break;
    const std::uint32_t size = U32(c + 4);
    const std::uint64_t c_end = ChunkEnd(in, size, end);
    if (Is(c, "strh") && size >= sizeof strh && c_end - in >= 8 + sizeof strh)
      have_strh = ReadAt(in + 8, strh, sizeof strh);
    else if (Is(c, "strf") && size >= sizeof strf && c_end - in >= 8 + sizeof strf)
      have_strf = ReadAt(in + 8, strf, sizeof strf);
    in = c_end;
  }
  if (!have_strh || !Is(strh, "vids") || have_video_) return true;  // Sound, text: not ours.
  if (!have_strf) {
    *error = "the video stream has no format";
    return false;
  }
  // strf is a BITMAPINFOHEADER: size, width, height (negative: top-down), planes and bits,
  // compression. strh: type, handler, flags, priority and language, initial frames, scale,
  // rate, start, length.
  if (!IsMjpeg(strf + 16) && !IsMjpeg(strh + 4)) {
    *error = "the video is " + Printable(strf + 16) + ", not Motion-JPEG";
    return false;
  }
  const auto w = static_cast<std::int32_t>(U32(strf + 4));
  const auto h = static_cast<std::int32_t>(U32(strf + 8));
  const std::int64_t ah = h < 0 ? -static_cast<std::int64_t>(h) : h;
  if (w <= 0 || w > media::kMaxJpegSide || ah <= 0 || ah > media::kMaxJpegSide) {
    *error =
        "the video's size " + std::to_string(w) + " x " + std::to_string(h) + " is not one read";
    return false;
  }
  if (stream > 99) {
    *error = "too many streams";
    return false;
  }
  width_ = w;
  height_ = static_cast<int>(ah);
  const std::uint32_t scale = U32(strh + 20), rate = U32(strh + 24);
  if (scale > 0 && rate > 0) fps_ = static_cast<double>(rate) / scale;
  frame_count_ = U32(strh + 32);
  chunk_id_[0] = static_cast<char>('0' + stream / 10);
  chunk_id_[1] = static_cast<char>('0' + stream % 10);
  have_video_ = true;
  return true;
}

bool MjpegAviReader::NextMovi() {
  // The frames go on in the next RIFF 'AVIX' (OpenDML), whose first list of frames is its movi.
  std::uint8_t h[12];
  for (std::uint64_t off = riff_end_; off + 12 <= file_size_;) {
    if (!ReadAt(off, h, 12) || !Is(h, "RIFF") || !Is(h + 8, "AVIX")) return false;
    // Sizes of 0: the RIFF being written when the recording was cut off; it runs to the end.
    const std::uint64_t end = U32(h + 4) == 0 ? file_size_ : ChunkEnd(off, U32(h + 4), file_size_);
    riff_end_ = end;
    int chunks = 0;
    for (std::uint64_t in = off + 12; in + 12 <= end && ++chunks <= kMaxHeaderChunks;) {
      std::uint8_t c[12];
      if (!ReadAt(in, c, 12)) return false;
      const std::uint64_t c_end = U32(c + 4) == 0 ? end : ChunkEnd(in, U32(c + 4), end);
      if (Is(c, "LIST") && Is(c + 8, "movi")) {
        pos_ = in + 12;
        movi_end_ = c_end;
        return true;
      }
      in = c_end;
    }
    off = end;
  }
  return false;
}

bool MjpegAviReader::Read(cv::Mat& image) {
  if (fd_ < 0 || at_end_) return false;
  for (int others = 0; others <= kMaxChunksBetweenFrames;) {
    if (pos_ + 8 > movi_end_) {
      if (!NextMovi()) break;
      continue;
    }
    std::uint8_t c[12];
    if (!ReadAt(pos_, c, 8)) break;
    const std::uint32_t size = U32(c + 4);
    if (Is(c, "LIST")) {  // A 'rec ' list groups a frame with its sound: its chunks follow.
      if (size < 4) break;
      pos_ += 12;
      ++others;
      continue;
    }
    if (pos_ + 8 + size > movi_end_) {  // Cut short: a recording that did not end cleanly.
      pos_ = movi_end_;
      continue;
    }
    const std::uint64_t data = pos_ + 8;
    pos_ = ChunkEnd(pos_, size, movi_end_);
    const bool frame = c[0] == static_cast<std::uint8_t>(chunk_id_[0]) &&
                       c[1] == static_cast<std::uint8_t>(chunk_id_[1]) && c[2] == 'd' &&
                       (c[3] == 'c' || c[3] == 'b');
    if (!frame || size == 0) {  // Not a frame, or a dropped one (no data: the last again).
      ++others;
      continue;
    }
    if (size > kMaxFrameBytes) {
      ++skipped_;
      continue;
    }
    if (buffer_.size() < size) buffer_.resize(size);
    if (!ReadAt(data, buffer_.data(), size)) break;
    if (!decoder_.Decode(buffer_.data(), size, image, nullptr)) {
      ++skipped_;
      continue;
    }
    ++read_;
    return true;
  }
  at_end_ = true;
  image.release();
  return false;
}

bool MjpegAviReader::Set(int property, double value) {
  if (property != cv::CAP_PROP_POS_FRAMES || value != 0 || fd_ < 0) return false;
  pos_ = first_movi_;
  movi_end_ = first_movi_end_;
  riff_end_ = first_riff_end_;
  at_end_ = false;
  read_ = 0;
  return true;
}

double MjpegAviReader::Get(int property) const {
  return media::CaptureProperty(property, width_, height_, fps_, frame_count_, read_);
}

}  // namespace idog::devices::camera
