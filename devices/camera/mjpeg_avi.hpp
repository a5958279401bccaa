// Motion-JPEG in AVI, read without OpenCV's videoio (issue 14): the format iDog's recorder
// writes (app/bus/recorder.cpp, `idog sim --video`) and the one a recorded walk is played back
// from as the camera. Reading it natively keeps the media plugin, and the FFmpeg and GStreamer
// libraries behind it, out of `idog run` when a recording stands in for the webcam. Any other
// video file still goes through the plugin (camera_source.cpp).
//
// The RIFF layout (Microsoft's AVI, with OpenDML's AVIX extensions for files over 1 GB): a
// header list `hdrl` with one `strl` per stream (`strh`: type, rate/scale, length; `strf`: for
// video a BITMAPINFOHEADER, width, height, compression), then `movi` lists holding the frames
// as `NNdc` chunks (NN the stream's number). The frames are read in order straight from `movi`;
// the index (`idx1`, `indx`) is not needed for that and is not trusted.
//
// The file is hostile until checked: every size is bounded by its parent chunk and the file
// before it is used, a frame by kMaxFrameBytes before its buffer grows, a picture by
// kMaxJpegSide (jpeg.hpp) before it is allocated. A frame that does not decode is skipped.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "devices/media/jpeg.hpp"
#include "devices/media/media.hpp"

namespace idog::devices::camera {

class MjpegAviReader final : public media::Capture {
 public:
  // The largest frame read: a 4096 x 4096 picture at the highest quality is under this.
  static constexpr std::uint32_t kMaxFrameBytes = 32u << 20;

  // Opens `path`; null, with `error` saying why, when it is not a Motion-JPEG AVI this reads.
  static std::unique_ptr<MjpegAviReader> Open(const std::string& path, std::string* error);
  ~MjpegAviReader() override;

  bool IsOpened() const override { return fd_ >= 0; }
  // The next frame that decodes, as 8-bit BGR; false at the end of the file.
  bool Read(cv::Mat& image) override;
  // CAP_PROP_POS_FRAMES 0 starts again; other properties cannot be set.
  bool Set(int property, double value) override;
  // CAP_PROP_FRAME_WIDTH, _HEIGHT, _FPS, _FRAME_COUNT and _POS_FRAMES, from the headers.
  double Get(int property) const override;
  std::string Backend() const override { return "IDOG_MJPEG_AVI"; }
  void Release() override;

  int width() const { return width_; }
  int height() const { return height_; }
  double fps() const { return fps_; }
  long frames_skipped() const { return skipped_; }  // Frames that did not decode.

 private:
  MjpegAviReader() = default;
  bool ReadAt(std::uint64_t offset, void* out, std::size_t n) const;
  bool ParseHeaders(std::string* error);
  bool ParseStreamList(std::uint64_t begin, std::uint64_t end, int stream, std::string* error);
  bool NextMovi();  // Moves to the next RIFF's `movi` list (OpenDML); false if none.

  int fd_ = -1;
  std::uint64_t file_size_ = 0;
  int width_ = 0, height_ = 0;
  double fps_ = 0;
  long frame_count_ = 0;
  char chunk_id_[4] = {'0', '0', 'd', 'c'};  // The video stream's frames: NNdc (or NNdb).
  bool have_video_ = false;
  std::uint64_t first_movi_ = 0, first_movi_end_ = 0;
  std::uint64_t pos_ = 0, movi_end_ = 0;  // Where the next chunk is, and its list's end.
  std::uint64_t riff_end_ = 0;            // The end of the RIFF that holds pos_.
  std::uint64_t first_riff_end_ = 0;
  bool at_end_ = false;
  long read_ = 0, skipped_ = 0;
  std::vector<std::uint8_t> buffer_;
  media::JpegDecoder decoder_;
};

}  // namespace idog::devices::camera
