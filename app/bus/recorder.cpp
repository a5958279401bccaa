#include "app/bus/recorder.hpp"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "app/bus/json.hpp"

namespace idog::app {

namespace {

// "2026-12-25_10-06-47", with "-N" when the second was taken.
bool IsSessionName(const std::string& name) {
  static constexpr const char* kShape = "dddd-dd-dd_dd-dd-dd";
  if (name.size() < 19) return false;
  for (std::size_t i = 0; i < 19; ++i) {
    const bool digit = name[i] >= '0' && name[i] <= '9';
    if (kShape[i] == 'd' ? !digit : name[i] != kShape[i]) return false;
  }
  if (name.size() == 19) return true;
  if (name[19] != '-' || name.size() == 20) return false;
  return name.find_first_not_of("0123456789", 20) == std::string::npos;
}

// Oldest first: by the time in the name, then by the number after it.
bool Older(const std::filesystem::path& a, const std::filesystem::path& b) {
  const std::string x = a.filename().string(), y = b.filename().string();
  if (x.compare(0, 19, y, 0, 19) != 0) return x.compare(0, 19, y, 0, 19) < 0;
  const auto n = [](const std::string& s) { return s.size() > 20 ? std::stol(s.substr(20)) : 1L; };
  return n(x) < n(y);
}

}  // namespace

std::vector<std::filesystem::path> RecordedSessions(const std::filesystem::path& root) {
  std::vector<std::filesystem::path> sessions;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(root, ec)) {
    std::error_code ignored;
    if (e.is_directory(ignored) && IsSessionName(e.path().filename().string()) &&
        std::filesystem::is_regular_file(e.path() / "events.jsonl", ignored)) {
      sessions.push_back(e.path());
    }
  }
  std::sort(sessions.begin(), sessions.end(), Older);
  return sessions;
}

std::filesystem::path NewSessionFolder(const std::filesystem::path& root,
                                       std::chrono::system_clock::time_point began) {
  const std::time_t t = std::chrono::system_clock::to_time_t(began);
  std::tm local{};
  localtime_r(&t, &local);
  char name[32];
  std::strftime(name, sizeof name, "%Y-%m-%d_%H-%M-%S", &local);
  std::filesystem::path folder = root / name;
  std::error_code ec;
  for (int n = 2; std::filesystem::exists(folder, ec); ++n) {
    folder = root / (std::string(name) + "-" + std::to_string(n));
  }
  return folder;
}

std::uintmax_t FolderBytes(const std::filesystem::path& folder) {
  std::uintmax_t bytes = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::recursive_directory_iterator(folder, ec)) {
    std::error_code ignored;
    if (e.is_regular_file(ignored)) bytes += e.file_size(ignored);
  }
  return bytes;
}

std::vector<std::filesystem::path> PruneSessions(const std::filesystem::path& root,
                                                 const std::filesystem::path& current, int keep,
                                                 std::uintmax_t max_bytes) {
  std::vector<std::filesystem::path> others;
  for (const auto& s : RecordedSessions(root)) {
    if (s != current) others.push_back(s);
  }
  std::uintmax_t total = current.empty() ? 0 : FolderBytes(current);
  std::vector<std::uintmax_t> sizes;
  for (const auto& s : others) total += sizes.emplace_back(FolderBytes(s));
  std::vector<std::filesystem::path> removed;
  const std::size_t may_keep = static_cast<std::size_t>(std::max(keep - 1, 0));
  for (std::size_t i = 0; i < others.size(); ++i) {
    const bool too_many = others.size() - i > may_keep;
    if (!too_many && total <= max_bytes) break;
    std::error_code ec;
    std::filesystem::remove_all(others[i], ec);
    if (ec) continue;
    total -= sizes[i];
    removed.push_back(others[i]);
  }
  return removed;
}

Recorder::Recorder(Bus& bus, std::string root, RecordLimits limits, double fps,
                   std::chrono::system_clock::time_point began)
    : bus_(bus), root_(std::move(root)), limits_(limits), fps_(fps), began_(began) {}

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
    if (full_) return;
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
  KeepWithinLimits();
}

void Recorder::KeepWithinLimits() {
  if (full_) return;
  const auto max_bytes = static_cast<std::uintmax_t>(limits_.max_mb * 1e6);
  for (const auto& gone : PruneSessions(root_, dir_, limits_.keep, max_bytes)) {
    Note("removed the oldest recording " + gone.string() + " to keep within " +
         std::to_string(static_cast<long>(limits_.max_mb)) + " MB");
  }
  if (FolderBytes(dir_) <= max_bytes) return;
  full_ = true;
  {
    std::lock_guard<std::mutex> lock(frame_mu_);
    if (video_) video_->Close();
    video_.reset();
    video_failed_ = true;
    frames_file_.close();
  }
  events_file_.close();
  scans_file_.close();
  Note("recording stopped: this session alone reached [record] max_mb (" +
       std::to_string(static_cast<long>(limits_.max_mb)) + " MB); guiding goes on");
}

Status Recorder::Open() {
  std::error_code ec;
  std::filesystem::create_directories(root_, ec);
  if (ec) return Status::Error("cannot make the recording folder " + root_ + ": " + ec.message());
  dir_ = NewSessionFolder(root_, began_).string();
  std::filesystem::create_directory(dir_, ec);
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
  bus_.Subscribe<msg::Scan>([this](const msg::Scan& s) {
    if (!full_) scans_file_ << msg::ToJson(s).dump() << '\n';
  });
  for (const auto& gone : PruneSessions(root_, dir_, limits_.keep,
                                        static_cast<std::uintmax_t>(limits_.max_mb * 1e6))) {
    Note("removed the oldest recording " + gone.string() + " (at most " +
         std::to_string(limits_.keep) + " sessions, " +
         std::to_string(static_cast<long>(limits_.max_mb)) + " MB)");
  }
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
