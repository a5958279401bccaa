#include "devices/camera/mjpeg_avi_writer.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "devices/camera/mjpeg_avi.hpp"
#include "devices/media/jpeg.hpp"

namespace idog::devices::camera {
namespace {

// The header's fixed sizes (bytes, chunk headers included): avih 8 + 56, strh 8 + 56, strf
// 8 + 40, the super index 8 + 24 + 16 a RIFF, dmlh 8 + 248.
constexpr std::uint32_t kIndxBytes = 24 + 16 * MjpegAviWriter::kMaxRiffs;
constexpr std::uint32_t kStrlBytes = 12 + (8 + 56) + (8 + 40) + (8 + kIndxBytes);
constexpr std::uint32_t kOdmlBytes = 12 + (8 + 248);
constexpr std::uint32_t kHdrlBytes = 12 + (8 + 56) + kStrlBytes + kOdmlBytes;
constexpr std::uint32_t kKeyFrame = 0x10;  // AVIIF_KEYFRAME: every JPEG frame is one.
constexpr std::uint32_t kHasIndex = 0x10;  // AVIF_HASINDEX.

class Bytes {
 public:
  Bytes& Id(const char* four) {
    b_.insert(b_.end(), four, four + 4);
    return *this;
  }
  Bytes& U8(std::uint8_t v) {
    b_.push_back(v);
    return *this;
  }
  Bytes& U16(std::uint16_t v) {
    for (int i = 0; i < 2; ++i) b_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    return *this;
  }
  Bytes& U32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    return *this;
  }
  Bytes& U64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) b_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    return *this;
  }
  Bytes& Zeros(std::size_t n) {
    b_.insert(b_.end(), n, 0);
    return *this;
  }
  std::size_t size() const { return b_.size(); }
  const std::uint8_t* data() const { return b_.data(); }

 private:
  std::vector<std::uint8_t> b_;
};

// The rate as AVI keeps it, rate / scale frames a second.
std::pair<std::uint32_t, std::uint32_t> RateScale(double fps) {
  if (!(fps > 0) || fps > 1000) fps = 15;
  if (std::abs(fps - std::round(fps)) < 1e-9)
    return {static_cast<std::uint32_t>(std::round(fps)), 1};
  return {static_cast<std::uint32_t>(std::lround(fps * 1000)), 1000};
}

}  // namespace

std::unique_ptr<MjpegAviWriter> MjpegAviWriter::Open(const std::string& path, cv::Size size,
                                                     const MjpegAviWriterOptions& options,
                                                     std::string* error) {
  if (size.width <= 0 || size.height <= 0 || size.width > media::kMaxJpegSide ||
      size.height > media::kMaxJpegSide) {
    if (error)
      *error = "cannot record frames of " + std::to_string(size.width) + " x " +
               std::to_string(size.height) + " pixels";
    return nullptr;
  }
  std::unique_ptr<MjpegAviWriter> w(new MjpegAviWriter());
  w->path_ = path;
  w->size_ = size;
  w->options_ = options;
  w->file_ = std::fopen(path.c_str(), "wbe");
  if (!w->file_) {
    if (error) *error = "cannot write " + path + ": " + std::strerror(errno);
    return nullptr;
  }
  if (!w->WriteHeader() || !w->StartRiff(true)) {
    if (error) *error = w->error_;
    return nullptr;
  }
  return w;
}

MjpegAviWriter::~MjpegAviWriter() { Close(); }

bool MjpegAviWriter::Fail(const std::string& why) {
  if (error_.empty()) error_ = path_ + ": " + why;
  if (file_) std::fclose(file_);
  file_ = nullptr;
  return false;
}

bool MjpegAviWriter::Put(const void* data, std::size_t n) {
  if (!file_) return false;
  if (n > 0 && std::fwrite(data, 1, n, file_) != n) return Fail(std::strerror(errno));
  pos_ += n;
  return true;
}

bool MjpegAviWriter::PutAt(std::uint64_t offset, const void* data, std::size_t n) {
  if (!file_) return false;
  if (fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0 ||
      std::fwrite(data, 1, n, file_) != n || fseeko(file_, static_cast<off_t>(pos_), SEEK_SET) != 0)
    return Fail(std::strerror(errno));
  return true;
}

bool MjpegAviWriter::PutU32At(std::uint64_t offset, std::uint32_t v) {
  Bytes b;
  b.U32(v);
  return PutAt(offset, b.data(), b.size());
}

bool MjpegAviWriter::WriteHeader() {
  const auto [rate, scale] = RateScale(options_.fps);
  const auto w = static_cast<std::uint32_t>(size_.width),
             h = static_cast<std::uint32_t>(size_.height);
  Bytes b;
  b.Id("RIFF").U32(0).Id("AVI ");  // The first RIFF's size: filled in by EndRiff.
  b.Id("LIST").U32(kHdrlBytes - 8).Id("hdrl");
  b.Id("avih").U32(56);
  b.U32(static_cast<std::uint32_t>(std::lround(1e6 * scale / rate)));  // Microseconds a frame.
  b.U32(0).U32(0).U32(kHasIndex);
  avih_frames_at_ = b.size();
  b.U32(0).U32(0).U32(1);  // Frames (of the first RIFF), initial frames, streams.
  avih_buffer_at_ = b.size();
  b.U32(0).U32(w).U32(h).Zeros(16);
  b.Id("LIST").U32(kStrlBytes - 8).Id("strl");
  b.Id("strh").U32(56).Id("vids").Id("MJPG").U32(0).U16(0).U16(0).U32(0);
  b.U32(scale).U32(rate).U32(0);
  strh_length_at_ = b.size();
  b.U32(0);  // Length: every frame.
  strh_buffer_at_ = b.size();
  b.U32(0).U32(0xFFFFFFFFu).U32(0);  // Suggested buffer, quality (default), sample size.
  b.U16(0).U16(0).U16(static_cast<std::uint16_t>(w)).U16(static_cast<std::uint16_t>(h));
  b.Id("strf").U32(40).U32(40).U32(w).U32(h).U16(1).U16(24).Id("MJPG").U32(w * h * 3).Zeros(16);
  indx_at_ = b.size();
  // The super index: wLongsPerEntry 4, bIndexSubType 0, bIndexType 0 (AVI_INDEX_OF_INDEXES),
  // the entries in use (filled in at the end), the chunks' id, reserved; an entry a RIFF.
  b.Id("indx").U32(kIndxBytes).U16(4).U8(0).U8(0).U32(0).Id("00dc").Zeros(12);
  b.Zeros(16 * kMaxRiffs);
  b.Id("LIST").U32(kOdmlBytes - 8).Id("odml").Id("dmlh").U32(248);
  dmlh_frames_at_ = b.size();
  b.Zeros(248);
  return Put(b.data(), b.size());
}

bool MjpegAviWriter::StartRiff(bool first) {
  if (!first && super_.size() >= static_cast<std::size_t>(kMaxRiffs))
    return Fail("the recording is full (" + std::to_string(kMaxRiffs) + " RIFFs)");
  Bytes b;
  if (!first) {
    riff_at_ = pos_;
    b.Id("RIFF").U32(0).Id("AVIX");
  }
  movi_at_ = pos_ + b.size();
  b.Id("LIST").U32(0).Id("movi");
  first_riff_ = first;
  chunks_.clear();
  return Put(b.data(), b.size());
}

bool MjpegAviWriter::EndRiff() {
  // The standard index of this RIFF's frames, closing its movi list.
  const auto n = static_cast<std::uint32_t>(chunks_.size());
  const std::uint64_t ix_at = pos_;
  // wLongsPerEntry 2, bIndexSubType 0, bIndexType 1 (AVI_INDEX_OF_CHUNKS), the entries in use,
  // the chunks' id, their base offset; then each frame's offset from the base and its size.
  Bytes ix;
  ix.Id("ix00").U32(24 + 8 * n).U16(2).U8(0).U8(1).U32(n).Id("00dc").U64(movi_at_).U32(0);
  for (const auto& [data_at, size] : chunks_) {
    ix.U32(static_cast<std::uint32_t>(data_at - movi_at_)).U32(size);
  }
  if (!Put(ix.data(), ix.size())) return false;
  super_.push_back({ix_at, 8 + 24 + 8 * n, n});
  if (!PutU32At(movi_at_ + 4, static_cast<std::uint32_t>(pos_ - movi_at_ - 8))) return false;
  if (first_riff_) {
    // idx1, the AVI 1.0 index, for the first RIFF: offsets from the movi list's type.
    Bytes idx;
    idx.Id("idx1").U32(16 * n);
    for (const auto& [data_at, size] : chunks_) {
      idx.Id("00dc").U32(kKeyFrame).U32(static_cast<std::uint32_t>(data_at - 8 - (movi_at_ + 8)));
      idx.U32(size);
    }
    if (!Put(idx.data(), idx.size())) return false;
    first_riff_frames_ = n;
  }
  if (!PutU32At(riff_at_ + 4, static_cast<std::uint32_t>(pos_ - riff_at_ - 8))) return false;
  chunks_.clear();
  return true;
}

bool MjpegAviWriter::WriteJpeg(const std::uint8_t* data, std::size_t size) {
  if (!file_) return false;
  if (size == 0 || size > MjpegAviReader::kMaxFrameBytes) return false;
  const auto n = static_cast<std::uint32_t>(size);
  const std::uint64_t need = 8 + n + (n & 1u) + 8 * (chunks_.size() + 1) + 32 +
                             (first_riff_ ? 16 * (chunks_.size() + 1) + 8 : 0);
  if (!chunks_.empty() && pos_ + need - riff_at_ > options_.riff_limit_bytes) {
    if (!EndRiff() || !StartRiff(false)) return false;
  }
  Bytes h;
  h.Id("00dc").U32(n);
  if (!Put(h.data(), h.size())) return false;
  chunks_.emplace_back(pos_, n);
  const std::uint8_t pad = 0;
  if (!Put(data, size) || ((n & 1u) && !Put(&pad, 1))) return false;
  max_chunk_ = std::max(max_chunk_, n);
  ++total_frames_;
  return true;
}

void MjpegAviWriter::Write(const cv::Mat& frame) {
  if (!file_ || frame.empty()) return;
  const cv::Mat* src = &frame;
  if (frame.size() != size_) {
    cv::resize(frame, resized_, size_, 0, 0, cv::INTER_AREA);
    src = &resized_;
  }
  if (!media::EncodeJpegNative(*src, options_.quality, jpeg_)) {
    error_ = path_ + ": a frame of type " + std::to_string(frame.type()) + " cannot be encoded";
    return;
  }
  WriteJpeg(jpeg_.data(), jpeg_.size());
}

void MjpegAviWriter::Flush() {
  if (file_ && std::fflush(file_) != 0) Fail(std::strerror(errno));
}

bool MjpegAviWriter::Close() {
  if (!file_) return error_.empty();
  if (!EndRiff()) return false;
  const auto total = static_cast<std::uint32_t>(total_frames_);
  Bytes super;
  for (const SuperEntry& e : super_) super.U64(e.offset).U32(e.size).U32(e.frames);
  const bool ok = PutU32At(avih_frames_at_, static_cast<std::uint32_t>(first_riff_frames_)) &&
                  PutU32At(avih_buffer_at_, max_chunk_) && PutU32At(strh_length_at_, total) &&
                  PutU32At(strh_buffer_at_, max_chunk_) && PutU32At(dmlh_frames_at_, total) &&
                  PutU32At(indx_at_ + 12, static_cast<std::uint32_t>(super_.size())) &&
                  (super.size() == 0 || PutAt(indx_at_ + 8 + 24, super.data(), super.size()));
  if (!ok) return false;
  if (std::fclose(file_) != 0) {
    file_ = nullptr;
    return Fail(std::strerror(errno));
  }
  file_ = nullptr;
  return true;
}

}  // namespace idog::devices::camera
