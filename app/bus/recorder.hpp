// `idog run --record DIR` (or `[record] dir`): keeps a session for later analysis (DESIGN.md,
// "Recording and replay"), each in a folder of its own under DIR named by the date and time it
// began (2026-12-25_10-06-47; -2, -3, ... when that is taken), never over another. The oldest
// sessions under DIR are removed first so that at most `keep` remain and all of them together
// stay within `max_mb`; a session that alone grows past it stops recording and says so. Only
// folders that are sessions (that name, with events.jsonl) are ever removed. In a session:
//   events.jsonl  one JSON object a line, {"channel": ..., "t_us": ..., ...}: vision results,
//                 drive commands, base reports, user commands, status, speech, vibration and
//                 log events, in the order the bus delivered them;
//   scans.jsonl   every raw laser scan (millimetres, with the URG's error codes);
//   frames.avi    every camera frame processed (Motion JPEG in AVI, at the camera's rate,
//                 written by devices/camera/mjpeg_avi_writer: no media plugin), with
//   frames.jsonl  the frame number and time of each, so frames and events line up.
// A recorded frames.avi can be the camera source of a later run ([camera] source).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "app/bus/bus.hpp"
#include "app/clock.hpp"
#include "devices/camera/mjpeg_avi_writer.hpp"
#include "nav_core/common/status.hpp"

namespace idog::app {

struct RecordLimits {
  double max_mb = 2000;
  int keep = 20;
};

// The session folders under `root`, oldest first.
std::vector<std::filesystem::path> RecordedSessions(const std::filesystem::path& root);
// A new session's folder under `root` for a session begun at `began` (local time).
std::filesystem::path NewSessionFolder(const std::filesystem::path& root,
                                       std::chrono::system_clock::time_point began);
// Removes the oldest sessions but `current` until at most `keep` remain (with `current`) and
// they total at most `max_bytes`; the folders removed.
std::vector<std::filesystem::path> PruneSessions(const std::filesystem::path& root,
                                                 const std::filesystem::path& current, int keep,
                                                 std::uintmax_t max_bytes);
std::uintmax_t FolderBytes(const std::filesystem::path& folder);

class Recorder {
 public:
  // `began`: the wall-clock time the run began, which names the session's folder.
  Recorder(Bus& bus, std::string root, RecordLimits limits, double fps,
           std::chrono::system_clock::time_point began);
  ~Recorder();
  // Makes the session's folder under the root (and the root) and the files, removes the oldest
  // sessions beyond the limits; then subscribes to the bus.
  Status Open();
  const std::string& folder() const { return dir_; }
  // Any thread (the vision worker).
  void Frame(std::int64_t frame, std::int64_t t_us, const cv::Mat& image);
  long events() const { return events_; }

 private:
  template <class M>
  void Keep(const char* channel);
  void FlushNowAndThen();
  // Once a second: the oldest others removed while the sessions outgrow max_mb; this one
  // stopped when it alone does.
  void KeepWithinLimits();
  void Note(const std::string& text);  // An event on the bus (any thread): the log shows it.

  Bus& bus_;
  std::string root_, dir_;
  RecordLimits limits_;
  double fps_;
  std::chrono::system_clock::time_point began_;
  std::atomic<bool> full_{false};  // Past max_mb alone: nothing more is written.
  std::ofstream events_file_, scans_file_, frames_file_;
  std::mutex frame_mu_;
  std::unique_ptr<devices::camera::MjpegAviWriter> video_;  // Opened with the first frame.
  bool video_failed_ = false;
  long events_ = 0;
  AppClock::time_point last_flush_ = AppClock::now();
  AppClock::time_point last_video_flush_ = AppClock::now();  // Under frame_mu_.
};

}  // namespace idog::app
