// `idog run --record DIR`: keeps a session for later analysis (DESIGN.md, "Recording and
// replay"). In DIR:
//   events.jsonl  one JSON object a line, {"channel": ..., "t_us": ..., ...}: vision results,
//                 drive commands, base reports, user commands, status, speech, vibration and
//                 log events, in the order the bus delivered them;
//   scans.jsonl   every raw laser scan (millimetres, with the URG's error codes);
//   frames.avi    every camera frame processed (Motion JPEG in AVI, at the camera's rate,
//                 written by devices/camera/mjpeg_avi_writer: no media plugin), with
//   frames.jsonl  the frame number and time of each, so frames and events line up.
// A recorded frames.avi can be the camera source of a later run ([camera] source).
#pragma once

#include <chrono>
#include <cstdint>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>

#include <opencv2/core/mat.hpp>

#include "app/bus/bus.hpp"
#include "app/clock.hpp"
#include "devices/camera/mjpeg_avi_writer.hpp"
#include "nav_core/common/status.hpp"

namespace idog::app {

class Recorder {
 public:
  Recorder(Bus& bus, std::string dir, double fps);
  ~Recorder();
  // Creates DIR (and its parents) and the files; then subscribes to the bus.
  Status Open();
  // Any thread (the vision worker).
  void Frame(std::int64_t frame, std::int64_t t_us, const cv::Mat& image);
  long events() const { return events_; }

 private:
  template <class M>
  void Keep(const char* channel);
  void FlushNowAndThen();
  void Note(const std::string& text);  // An event on the bus (any thread): the log shows it.

  Bus& bus_;
  std::string dir_;
  double fps_;
  std::ofstream events_file_, scans_file_, frames_file_;
  std::mutex frame_mu_;
  std::unique_ptr<devices::camera::MjpegAviWriter> video_;  // Opened with the first frame.
  bool video_failed_ = false;
  long events_ = 0;
  AppClock::time_point last_flush_ = AppClock::now();
  AppClock::time_point last_video_flush_ = AppClock::now();  // Under frame_mu_.
};

}  // namespace idog::app
