// Motion-JPEG in AVI, written without OpenCV's videoio (issue 14): `idog run --record` and
// `idog sim --video` keep their frames with it, so that recording a walk does not load the
// media plugin and the ~55 MB of FFmpeg and GStreamer libraries behind it. The frames are
// encoded with TurboJPEG (jpeg.hpp).
//
// The layout is the one FFmpeg writes, read by FFmpeg, VLC, OpenCV and MjpegAviReader: RIFF
// 'AVI ' with hdrl (avih; one strl with strh, a BITMAPINFOHEADER strf and an OpenDML super index
// `indx`; odml/dmlh with the total frame count), a movi list of 00dc frames closed by its
// standard index `ix00`, and idx1 for the first RIFF. Past `riff_limit_bytes` (1 GB, as
// OpenDML asks) the frames go on in RIFF 'AVIX' lists, each with its movi and ix00, so a
// recording may be as long as the disk allows (256 RIFFs: 256 GB).
//
// Sizes and counts are filled in when it closes; a recording cut off (the power went) has
// zeros there and its frames still read (MjpegAviReader reads such files; FFmpeg too).
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace idog::devices::camera {

struct MjpegAviWriterOptions {
  double fps = 15;
  int quality = 80;                           // JPEG quality, 1 to 100.
  std::uint64_t riff_limit_bytes = 1u << 30;  // Where a RIFF ends and the next begins.
};

class MjpegAviWriter {
 public:
  static constexpr int kMaxRiffs = 256;  // Entries the super index holds.

  // Creates `path` for frames of `size`; null, with `error` saying why.
  static std::unique_ptr<MjpegAviWriter> Open(const std::string& path, cv::Size size,
                                              const MjpegAviWriterOptions& options,
                                              std::string* error);
  ~MjpegAviWriter();  // Closes.
  MjpegAviWriter(const MjpegAviWriter&) = delete;
  MjpegAviWriter& operator=(const MjpegAviWriter&) = delete;

  bool IsOpened() const { return file_ != nullptr; }
  // An 8-bit BGR or grey frame (resized to the file's size if another). A failed write (a full
  // disk) closes the file with what it holds; error() says why.
  void Write(const cv::Mat& frame);
  bool WriteJpeg(const std::uint8_t* data, std::size_t size);  // An encoded frame, as is.
  // Hands what is written to the system (the recorder, once a second): a crash then loses
  // only what came after, and the file reads as a recording that was cut off.
  void Flush();
  // Fills in the sizes, counts and indexes; false if the file could not be completed.
  bool Close();

  long frames() const { return total_frames_; }
  const std::string& error() const { return error_; }

 private:
  MjpegAviWriter() = default;
  bool WriteHeader();
  bool StartRiff(bool first);
  bool EndRiff();
  bool Put(const void* data, std::size_t n);
  bool PutAt(std::uint64_t offset, const void* data, std::size_t n);
  bool PutU32At(std::uint64_t offset, std::uint32_t v);
  bool Fail(const std::string& why);

  std::FILE* file_ = nullptr;
  std::string path_, error_;
  cv::Size size_;
  MjpegAviWriterOptions options_;
  std::uint64_t pos_ = 0;  // Where the next byte goes.
  // Where the header's fields to fill in are.
  std::uint64_t avih_frames_at_ = 0, avih_buffer_at_ = 0, strh_length_at_ = 0, strh_buffer_at_ = 0,
                indx_at_ = 0, dmlh_frames_at_ = 0;
  // The RIFF being written: its start, its movi list's start, its frames' data offsets and sizes.
  std::uint64_t riff_at_ = 0, movi_at_ = 0;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> chunks_;
  bool first_riff_ = true;
  long first_riff_frames_ = 0, total_frames_ = 0;
  std::uint32_t max_chunk_ = 0;
  struct SuperEntry {
    std::uint64_t offset;
    std::uint32_t size, frames;
  };
  std::vector<SuperEntry> super_;
  std::vector<std::uint8_t> jpeg_;
  cv::Mat resized_;
};

}  // namespace idog::devices::camera
