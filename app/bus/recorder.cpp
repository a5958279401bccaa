#include "app/bus/recorder.hpp"

#include <cstdio>
#include <filesystem>

#include "app/bus/json.hpp"

namespace idog::app {

Recorder::Recorder(Bus& bus, std::string dir, double fps)
    : bus_(bus), dir_(std::move(dir)), fps_(fps) {}

Recorder::~Recorder() {
  std::lock_guard<std::mutex> lock(frame_mu_);
  // The bus may no longer deliver at this point: say it where the log goes.
  if (video_ && !video_->Close())
    std::fprintf(stderr, "idog: the recording's video is incomplete: %s\n",
                 video_->error().c_str());
  video_.reset();
}

void Recorder::Note(const std::string& text) {
  msg::Event e;
  e.t_us = msg::NowMicros();
  e.module = "recorder";
  e.text = text;
  bus_.Publish(std::move(e));
}

template <class M>
void Recorder::Keep(const char* channel) {
  bus_.Subscribe<M>([this, channel](const M& m) {
    nlohmann::json j = msg::ToJson(m);
    j["channel"] = channel;
    events_file_ << j.dump() << '\n';
    ++events_;
    FlushNowAndThen();
  });
}

void Recorder::FlushNowAndThen() {
  // Once a second: a crash loses at most the last second of events and scans.
  const auto now = AppClock::now();
  if (now - last_flush_ < std::chrono::seconds(1)) return;
  last_flush_ = now;
  events_file_.flush();
  scans_file_.flush();
}

Status Recorder::Open() {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) return Status::Error("cannot make the recording folder " + dir_ + ": " + ec.message());
  events_file_.open(dir_ + "/events.jsonl");
  scans_file_.open(dir_ + "/scans.jsonl");
  frames_file_.open(dir_ + "/frames.jsonl");
  if (!events_file_ || !scans_file_ || !frames_file_)
    return Status::Error("cannot write in the recording folder " + dir_);
  Keep<msg::Vision>(msg::Vision::kChannel);
  Keep<msg::Drive>(msg::Drive::kChannel);
  Keep<msg::Base>(msg::Base::kChannel);
  Keep<msg::User>(msg::User::kChannel);
  Keep<msg::Status>(msg::Status::kChannel);
  Keep<msg::Speech>(msg::Speech::kChannel);
  Keep<msg::Haptic>(msg::Haptic::kChannel);
  Keep<msg::Handle>(msg::Handle::kChannel);
  Keep<msg::Event>(msg::Event::kChannel);
  bus_.Subscribe<msg::Scan>(
      [this](const msg::Scan& s) { scans_file_ << msg::ToJson(s).dump() << '\n'; });
  return Status::Ok();
}

void Recorder::Frame(std::int64_t frame, std::int64_t t_us, const cv::Mat& image) {
  std::lock_guard<std::mutex> lock(frame_mu_);
  if (video_failed_) return;
  if (!video_) {
    devices::camera::MjpegAviWriterOptions o;
    o.fps = fps_;
    std::string why;
    video_ = devices::camera::MjpegAviWriter::Open(dir_ + "/frames.avi", image.size(), o, &why);
    if (!video_) {
      video_failed_ = true;
      Note("the camera's frames are not recorded: " + why);
      return;
    }
  }
  video_->Write(image);  // Grey or BGR.
  if (!video_->IsOpened()) {
    video_failed_ = true;
    Note("the camera's frames stopped being recorded: " + video_->error());
    return;
  }
  frames_file_ << nlohmann::json{{"frame", frame}, {"t_us", t_us}}.dump() << '\n';
  // Once a second, as the events: a crash loses at most the last second of frames.
  const auto now = AppClock::now();
  if (now - last_video_flush_ >= std::chrono::seconds(1)) {
    last_video_flush_ = now;
    video_->Flush();
    frames_file_.flush();
  }
}

}  // namespace idog::app
